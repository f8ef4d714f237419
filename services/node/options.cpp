#include "options.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "afeis/common/data_dir.hpp"

namespace afeis::services {

void add_common_flags(Flags& flags, const CommonDefaults& defaults) {
  flags.value("domain", "N", defaults.domain_help, defaults.domain)
      .value("profiles", "FILE", "Fast DDS QoS profile file", default_profiles_path())
      .value("log-level", "LEVEL", "error, warn, info or debug", defaults.log_level);
  const char* security = std::getenv("AFEIS_SECURITY");
  flags.value("security", "DIR",
              "DDS Security: authenticate, check permissions and encrypt with the identity named after this "
              "service's id in DIR, made by 'afeis security init' (docs/security.md); default $AFEIS_SECURITY",
              security != nullptr && *security != '\0' ? std::optional<std::string>(security) : std::nullopt);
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
  if (auto dir = flags.get("security")) {
    if (dir->empty()) return Error{"--security: empty (give the directory made by 'afeis security init')"};
    if (!std::filesystem::is_directory(*dir)) {
      return Error{"--security " + *dir + ": no such directory (make it with 'afeis security init " + *dir + "')"};
    }
    o.security_dir = *dir;
  }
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
  return data_path("deploy/afeis-profiles.xml");
}

namespace {

// `path` as Fast DDS will read it, or why it cannot.
Status readable(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return Error{"--security: " + path + " (" + what + "): no such file"};
  if (!std::filesystem::is_regular_file(path, ec)) {
    return Error{"--security: " + path + " (" + what + "): not a regular file"};
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in || in.peek() == std::ifstream::traits_type::eof()) {
    return Error{"--security: " + path + " (" + what + "): cannot read: " +
                 (errno != 0 ? std::string(std::strerror(errno)) : std::string("empty"))};
  }
  return Status::Ok();
}

}  // namespace

Result<SecurityFiles> security_files(const std::string& dir, const std::string& name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path root = fs::absolute(dir, ec);
  const fs::path id = root / "identities" / name;
  if (!fs::is_directory(id, ec)) {
    return Error{"--security " + dir + ": no identity '" + name + "' (no directory " + id.string() +
                 "; issue one with 'afeis security issue " + dir + " --role ROLE --name " + name + "')"};
  }
  SecurityFiles f;
  f.identity_ca = (root / "identity_ca" / "cert.pem").string();
  f.certificate = (id / "cert.pem").string();
  f.private_key = (id / "key.pem").string();
  f.permissions_ca = (root / "permissions_ca" / "cert.pem").string();
  f.governance = (root / "governance.p7s").string();
  f.permissions = (id / "permissions.p7s").string();
  AFEIS_CHECK(readable(f.identity_ca, "the Identity CA's certificate"));
  AFEIS_CHECK(readable(f.permissions_ca, "the Permissions CA's certificate"));
  AFEIS_CHECK(readable(f.governance, "the signed governance"));
  AFEIS_CHECK(readable(f.certificate, "the identity's certificate"));
  AFEIS_CHECK(readable(f.private_key, "the identity's private key"));
  AFEIS_CHECK(readable(f.permissions, "the identity's signed permissions"));
  return f;
}

Status use_identity(CommonOptions* common, const std::string& name) {
  if (common->security_dir.empty()) return Status::Ok();
  AFEIS_TRY(files, security_files(common->security_dir, name));
  common->security = *files;
  return Status::Ok();
}

}  // namespace afeis::services
