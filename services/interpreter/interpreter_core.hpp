// The interpreter service's decisions, without DDS: per-camera confirmation
// filters, the merge of one gesture seen by two cameras, the signal journal
// and its replay, the AFEIS interpreter, the choice of the target vehicle and
// the check of a program against its capabilities. The shell
// (interpreter_service.cpp) feeds it what the topics bring and publishes
// what it produces; tests drive it with plain values and their own clock.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "afeis/common/journal.hpp"
#include "afeis/common/result.hpp"
#include "afeis/interpreter/confirmation.hpp"
#include "afeis/interpreter/interpreter.hpp"
#include "afeis/vehicle/adapter.hpp"
#include "interpreter_settings.hpp"
#include "plain_types.hpp"

namespace afeis::services {

// One recognizer frame: the class it saw (an index into its vocabulary, or
// -1 for none) at the recognizer's time `t_ms` [ms].
struct FrameInput {
  std::string source;
  std::int64_t t_ms = 0;
  int class_index = -1;
  float confidence = 0.0f;
};

// What a vehicle acknowledged.
struct AckInput {
  std::string vehicle_id, program_id;
  AckKind kind = AckKind::kAccepted;
  std::string reason;
};

// A confirmed signal and what became of it (afeis/signals).
struct SignalOutput {
  std::int64_t index = 0;  // in the whole input stream, from 0
  std::string gesture;
  interpreter::Disposition disposition = interpreter::Disposition::kAccepted;
  std::string source;  // the camera that confirmed it
};

// A program to publish (vehicle/programs).
struct ProgramOutput {
  std::string vehicle_id;  // or kAllVehicles
  std::string program_id;  // "<interpreter id>/<seq>"
  std::uint64_t seq = 0;
  bool abort = false;
  interpreter::Program program;
  std::int64_t stamp_ms = 0;  // when the signal that completed it was accepted [ms since the epoch]
};

// What the diver has entered and defined (afeis/state).
struct StateOutput {
  std::vector<std::string> pending, expected_kinds, expected_gestures;  // expected_gestures: at most 256
  int active_keymap = 0;
  std::string target;  // empty: all vehicles
  struct Function {
    int slot = 0;
    std::int64_t commands = 0;
    std::vector<std::string> source;
    int source_keymap = 0;
  };
  std::vector<Function> functions;
  std::vector<std::pair<int, double>> variables;
  std::string last_error;
  std::int64_t last_error_index = -1;  // the signal it names; -1: none (a vehicle's refusal)
  std::uint64_t programs_sent = 0;
};

// One keymap file as afeis/keymaps shows it.
struct KeymapTableOutput {
  int slot = 0;
  std::string name;  // the file's name, without its folder
  // Every gesture the file names and interpreter::describe of its meaning, by gesture name.
  std::vector<std::pair<std::string, std::string>> entries;
};

// The keymap set for afeis/keymaps, by slot, within the IDL's bounds (32
// files of 256 gestures; names of 128 characters, gestures of 64, meanings
// of 160): whatever exceeds them is cut, each cut logged as a warning, so
// that the sample is always written.
std::vector<KeymapTableOutput> keymap_tables(const interpreter::KeymapSet& set);

class InterpreterCore {
 public:
  // Takes the journal opened at settings.journal_path().
  InterpreterCore(InterpreterSettings settings, LineJournal journal);

  // Replays the journal: restores the diver's functions, variables and keymap
  // and the count of programs sent. A line it cannot read is logged with
  // the journal's file and line and skipped; the next program id then skips
  // one id per skipped line. Its one output: the last program sent to each
  // target, queued to be sent again with its own id and time (take_programs),
  // since a kill may have come between its journal line and its sample.
  // Always Ok.
  Status restore();

  // A recognizer's class names (gesture/vocabulary); its frames are read
  // through them. Gestures no keymap names are logged and ignored.
  void on_vocabulary(const std::string& source, std::vector<std::string> names, const std::string& model);
  // A vehicle's capabilities (vehicle/capabilities).
  void on_capabilities(const std::string& vehicle_id, vehicle::Capabilities capabilities, const std::string& kind);
  // A status from the vehicle (it is alive), and its liveliness lost.
  void on_status(const std::string& vehicle_id);
  void on_vehicle_lost(const std::string& vehicle_id);
  // An ack; those of other interpreters' programs are ignored. A rejection
  // becomes the last error.
  void on_ack(const AckInput& ack);
  // One frame, received at `now_ms` (our clock) [ms]. A signal it confirms
  // is journalled before anything else happens; one that cannot be (a full
  // disk) is refused: afeis/signals REJECTED, the state's last error names
  // the journal and the reason, and nothing the diver entered is changed.
  void on_frame(const FrameInput& frame, std::int64_t now_ms);
  // Time passes: confirmation windows close, a statement idle past the
  // timeout is dropped.
  void tick(std::int64_t now_ms);
  // A publication failed in the shell: it becomes the last error.
  void on_send_failed(const std::string& message);

  // What was produced since the last call, in order.
  std::vector<SignalOutput> take_signals();
  std::vector<ProgramOutput> take_programs();
  // True once after anything in state() changed.
  bool take_state_changed();
  StateOutput state() const;

  const InterpreterSettings& settings() const { return s_; }

 private:
  struct VehicleInfo {
    std::optional<vehicle::Capabilities> capabilities;
    bool alive = false;
    bool status_seen = false;
  };

  std::int64_t source_now(const std::string& source, std::int64_t now) const;
  void accept(const std::string& gesture, const std::string& source, std::int64_t now);
  void handle(const interpreter::Event& e);
  Result<std::string> target() const;
  std::string target_text() const;
  Status check(const std::string& target_id, const interpreter::Program& program) const;
  void set_error(std::string message, std::int64_t index);
  // False (and a warning, once per id) when a sample names `id` badly.
  bool good_id(const std::string& id, const char* what);

  InterpreterSettings s_;
  interpreter::Interpreter interp_;
  LineJournal journal_;

  std::map<std::string, std::vector<std::string>> class_names_;  // per recognizer
  std::set<std::string> warned_vocabulary_;
  std::set<std::string> warned_ids_;
  std::map<std::string, std::unique_ptr<interpreter::ConfirmationFilter>> filters_;
  std::map<std::string, std::pair<std::int64_t, std::int64_t>> last_frame_;  // source → (its t, our t) [ms]
  std::map<std::string, VehicleInfo> vehicles_;

  std::string last_gesture_, last_source_;
  std::int64_t last_accept_ms_ = 0;
  std::int64_t signal_index_ = 0;
  std::uint64_t seq_ = 0;  // programs sent
  std::string last_error_;
  std::int64_t last_error_index_ = -1;
  bool changed_ = true;
  std::vector<SignalOutput> signals_;
  std::vector<ProgramOutput> programs_;
};

// The words the log uses for a disposition.
const char* disposition_text(interpreter::Disposition d);

}  // namespace afeis::services
