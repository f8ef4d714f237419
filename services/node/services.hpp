// The services' entry points: `afeis <service> ARGS`. Each returns the exit
// code (0 ok, 1 failed, 2 usage) and runs until SIGINT/SIGTERM.
#pragma once

#include <string>
#include <vector>

namespace afeis::services {

int run_recognizer(const std::vector<std::string>& args);
int run_interpreter(const std::vector<std::string>& args);
int run_vehicle(const std::vector<std::string>& args);
int run_console(const std::vector<std::string>& args);
int run_demo(const std::vector<std::string>& args);
int run_record(const std::vector<std::string>& args);  // and `afeis record info`
int run_replay(const std::vector<std::string>& args);

}  // namespace afeis::services
