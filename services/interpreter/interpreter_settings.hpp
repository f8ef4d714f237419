// The interpreter service's settings: its YAML file (deploy/config/interpreter.yaml
// documents every key) and its flags, merged here and nowhere else.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "afeis/common/flags.hpp"
#include "afeis/common/result.hpp"
#include "afeis/interpreter/confirmation.hpp"
#include "afeis/interpreter/interpreter.hpp"
#include "afeis/interpreter/keymap.hpp"

namespace afeis::services {

struct InterpreterSettings {
  std::string id = "interpreter";  // interpreter_id; program ids are "<id>/<n>"
  std::string keymaps_dir;
  interpreter::KeymapSet keymaps;  // loaded from keymaps_dir, checked against the vocabulary
  std::string state_dir;
  bool fresh = false;              // forget the journal
  interpreter::ConfirmationConfig confirmation;
  interpreter::InterpreterOptions options;
  std::set<std::string> sources;      // recognizers listened to; empty: all
  int target_variable = -1;           // variable slot that selects the vehicle; -1: none
  std::vector<std::string> vehicles;  // its value n (1-based) → vehicles[n-1]
  std::int64_t merge_ms = 500;        // same gesture from another camera within this: one signal [ms]

  // The signal journal: <state_dir>/<id>.signals.
  std::string journal_path() const { return state_dir + "/" + id + ".signals"; }
};

// The command line of `afeis interpreter`: its usage, help and own flags.
Flags interpreter_flags();
// Reads --config's file and the flags, loads the vocabulary and the keymaps.
// Errors name the file, line and key, or the flag.
Result<InterpreterSettings> read_interpreter_settings(const Flags& flags);

}  // namespace afeis::services
