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
// afeis synth dataset|video|sheet: the synthetic diver's training frames,
// videos of gesture scripts, and the gesture sheet.
int run_synth(const std::vector<std::string>& args);
// afeis calibrate: the glove's colour range from a sample image.
int run_calibrate(const std::vector<std::string>& args);
// afeis collect: a guided capture of a team's own glove data.
int run_collect(const std::vector<std::string>& args);
// afeis train / afeis eval: the gesture CNN.
int run_train(const std::vector<std::string>& args);
int run_eval(const std::vector<std::string>& args);
// afeis trials: the paper's field trials on the synthetic diver, without DDS.
int run_trials(const std::vector<std::string>& args);
// afeis security init|issue: runs deploy/security/afeis-security.sh (docs/security.md).
int run_security(const std::vector<std::string>& args);

}  // namespace afeis::app
