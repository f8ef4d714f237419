// The afeis subcommands. Each takes its arguments (after the subcommand's
// name) and returns the process exit code (flags.hpp: 0 ok, 1 failed, 2 usage).
#pragma once

#include <string>
#include <vector>

namespace afeis::app {

// afeis dryrun: rehearse a program from gesture names or a frame stream.
int run_dryrun(const std::vector<std::string>& args);
// afeis keymap check: validate a keymap set.
int run_keymap(const std::vector<std::string>& args);
// afeis calibrate: the glove's colour range from a sample image.
int run_calibrate(const std::vector<std::string>& args);

}  // namespace afeis::app
