// The flags every service takes (--domain, --profiles, --log-level), read in
// one place. No DDS here: the node reads the result.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "afeis/common/flags.hpp"
#include "afeis/common/result.hpp"
#include "log.hpp"

namespace afeis::services {

struct CommonOptions {
  int domain = 0;
  std::string profiles;  // the QoS profile file
  LogLevel log_level = LogLevel::kInfo;
};

// The defaults --help shows; the demo has its own (a private domain, quieter services).
struct CommonDefaults {
  std::optional<std::string> domain = "0";  // nullopt: no default shown (the caller picks one)
  std::string domain_help = "DDS domain id, 0-232";
  std::string log_level = "info";
};

// Adds --domain, --profiles and --log-level to `flags`.
void add_common_flags(Flags& flags, const CommonDefaults& defaults = {});
// Reads them back; the error names the flag. `fallback_domain` when --domain
// has no default and was not given.
Result<CommonOptions> common_options(const Flags& flags, int fallback_domain = 0);
// Parses `args` against `flags` (the caller's own flags plus the common ones,
// which this adds). Returns the exit code when the program must not go on
// (--help: 0; a bad flag: 2, the message printed), else nullopt with
// `common` filled in.
std::optional<int> parse_service_flags(Flags& flags, const std::vector<std::string>& args, CommonOptions* common,
                                       const CommonDefaults& defaults = {}, int fallback_domain = 0);

// $AFEIS_PROFILES, else the source tree's deploy/afeis-profiles.xml.
std::string default_profiles_path();

}  // namespace afeis::services
