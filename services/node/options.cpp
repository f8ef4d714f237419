#include "options.hpp"

#include <cstdlib>
#include <filesystem>

namespace afeis::services {

void add_common_flags(Flags& flags, const CommonDefaults& defaults) {
  flags.value("domain", "N", defaults.domain_help, defaults.domain)
      .value("profiles", "FILE", "Fast DDS QoS profile file", default_profiles_path())
      .value("log-level", "LEVEL", "error, warn, info or debug", defaults.log_level);
}

Result<CommonOptions> common_options(const Flags& flags, int fallback_domain) {
  CommonOptions o;
  o.domain = fallback_domain;
  if (flags.get("domain")) {
    AFEIS_TRY(domain, flags.get_int("domain", 0, 232));
    o.domain = static_cast<int>(*domain);
  }
  o.profiles = *flags.get("profiles");
  if (!std::filesystem::is_regular_file(o.profiles)) {
    return Error{"--profiles " + o.profiles + ": no such file"};
  }
  const std::string level = *flags.get("log-level");
  if (level == "error") o.log_level = LogLevel::kError;
  else if (level == "warn") o.log_level = LogLevel::kWarn;
  else if (level == "info") o.log_level = LogLevel::kInfo;
  else if (level == "debug") o.log_level = LogLevel::kDebug;
  else return Error{"--log-level '" + level + "': expected error, warn, info or debug"};
  return o;
}

std::optional<int> parse_service_flags(Flags& flags, const std::vector<std::string>& args, CommonOptions* common,
                                       const CommonDefaults& defaults, int fallback_domain) {
  add_common_flags(flags, defaults);
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  auto c = common_options(flags, fallback_domain);
  if (!c.ok()) return flags.usage_error(c.error().message);
  *common = *c;
  return std::nullopt;
}

std::string default_profiles_path() {
  if (const char* env = std::getenv("AFEIS_PROFILES"); env != nullptr && *env != '\0') return env;
  return std::string(AFEIS_DEPLOY_DIR) + "/afeis-profiles.xml";
}

}  // namespace afeis::services
