// afeis security: the DDS Security material of a deployment (docs/security.md).
// The work is the data directory's deploy/security/afeis-security.sh, a script around the openssl
// command (auditable, the commands an operator would type); this runs it.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "afeis/common/data_dir.hpp"
#include "afeis/common/flags.hpp"

namespace afeis::app {

int run_security(const std::vector<std::string>& args) {
  const std::string script = data_path("deploy/security/afeis-security.sh");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(script, ec)) {
    std::cerr << "afeis security: " << script << ": missing (it ships in the data directory: the source tree, or /usr/share/afeis installed)\n";
    return kExitFailed;
  }
  std::vector<char*> argv;
  std::string shell = "/bin/bash";
  argv.push_back(shell.data());
  std::string path = script;
  argv.push_back(path.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  ::execv(shell.c_str(), argv.data());
  std::cerr << "afeis security: cannot run " << shell << ": " << std::strerror(errno) << "\n";
  return kExitFailed;
}

}  // namespace afeis::app
