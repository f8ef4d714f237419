// The flags every service takes (--domain, --profiles, --log-level,
// --security), read in one place. No DDS here: the node reads the result.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "afeis/common/flags.hpp"
#include "afeis/common/result.hpp"
#include "log.hpp"

namespace afeis::services {

// The files of one DDS Security identity (docs/security.md), absolute paths.
struct SecurityFiles {
  std::string identity_ca;     // DIR/identity_ca/cert.pem
  std::string certificate;     // DIR/identities/NAME/cert.pem
  std::string private_key;     // DIR/identities/NAME/key.pem
  std::string permissions_ca;  // DIR/permissions_ca/cert.pem
  std::string governance;      // DIR/governance.p7s
  std::string permissions;     // DIR/identities/NAME/permissions.p7s
};

struct CommonOptions {
  int domain = 0;
  std::string profiles;  // the QoS profile file
  LogLevel log_level = LogLevel::kInfo;
  std::string security_dir;  // --security DIR; "": no DDS Security
  // The identity the node's participant uses; unset: a plain participant.
  // Filled in from security_dir and the service's id (security_files).
  std::optional<SecurityFiles> security;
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

// $AFEIS_PROFILES, else the data directory's deploy/afeis-profiles.xml
// (afeis/common/data_dir.hpp; installed, that is /etc/afeis/afeis-profiles.xml).
std::string default_profiles_path();

// The identity NAME of the security directory DIR: DIR/identities/NAME/
// {cert.pem,key.pem,permissions.p7s} and the deployment's CA certificates
// and governance. Fails naming the first file that is missing or cannot be
// read, and NAME when DIR has no such identity.
Result<SecurityFiles> security_files(const std::string& dir, const std::string& name);
// Fills in common->security for identity `name` when --security was given.
Status use_identity(CommonOptions* common, const std::string& name);

}  // namespace afeis::services
