// The confirmation filter's settings as flags, for the subcommands that run
// the filter in-process (afeis dryrun --frames, afeis trials).
#pragma once

#include <string>

#include "afeis/common/flags.hpp"
#include "afeis/common/result.hpp"
#include "afeis/interpreter/confirmation.hpp"

namespace afeis::app {

// Declares --window-ms, --threshold, --min-confidence, --edge-window-ms,
// --accept-support, --release-support, --min-frames, --repeat-gap-ms and
// --weighted, their defaults those of `defaults`.
void add_confirmation_flags(Flags& flags, const interpreter::ConfirmationConfig& defaults = {});
// The filter the flags ask for: `defaults` with what they change, its mode
// from --`mode_flag`; the error names the flag (or the field validate() rejects).
Result<interpreter::ConfirmationConfig> confirmation_config(const Flags& flags, const std::string& mode_flag,
                                                            const interpreter::ConfirmationConfig& defaults = {});

}  // namespace afeis::app
