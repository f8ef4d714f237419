// The console's core: the topside's picture of the whole system, built from
// every topic's samples: what each camera sees, what the diver has entered,
// every vehicle's status and liveliness, programs and acks. No DDS entity:
// the Observer (observer.hpp) feeds it from the topics; tests feed it samples.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "afeis/interpreter/program.hpp"
#include "afeis/msg/afeis.h"
#include "afeis/vehicle/adapter.hpp"

namespace afeis::services {

struct VehicleView {
  std::string id;
  std::optional<vehicle::Capabilities> capabilities;
  std::optional<msg::VehicleStatus> status;  // the last one
  bool alive = false;
  std::vector<std::string> completed, aborted, rejected;  // program ids, in ack order
  int feedback = 0;  // ACK_FEEDBACK acks seen
  int writers_removed = 0;  // its status writer was removed (the process left or its lease ran out)
};

struct ProgramView {
  msg::Program program;
  std::map<std::string, std::vector<msg::AckKind>> acks;  // vehicle → acks, in order
};

// The console's picture, built from samples it is given (no participant:
// the Observer below, or a test, feeds it). Each on_* returns the lines of
// news the sample makes, for a person; most samples make none.
class ConsoleCore {
 public:
  std::vector<std::string> on_vocabulary(const msg::GestureVocabulary& v);
  std::vector<std::string> on_frame(const msg::GestureFrame& f);
  std::vector<std::string> on_signal(const msg::Signal& s);
  std::vector<std::string> on_state(const msg::InterpreterState& s);
  std::vector<std::string> on_capabilities(const msg::VehicleCapabilities& c);
  std::vector<std::string> on_status(const msg::VehicleStatus& s);
  // The vehicle's status writer lost (or regained) its liveliness.
  std::vector<std::string> on_liveliness(const std::string& vehicle_id, bool alive);
  // The vehicle's status writer is gone for good (its process left or its
  // lease ran out): not alive until a new writer of it writes a status.
  std::vector<std::string> on_writer_removed(const std::string& vehicle_id);
  std::vector<std::string> on_program(const msg::Program& p);
  std::vector<std::string> on_ack(const msg::ProgramAck& a);

  const std::map<std::string, VehicleView>& vehicles() const { return vehicles_; }
  const std::map<std::string, msg::InterpreterState>& interpreters() const { return states_; }
  const std::map<std::string, ProgramView>& programs() const { return programs_; }
  const std::vector<msg::Signal>& signals() const { return signals_; }
  // Per camera: the gesture names.
  const std::map<std::string, std::vector<std::string>>& vocabularies() const { return vocabularies_; }
  std::uint64_t frames() const { return frames_; }
  // The commands of the programs `vehicle_id` acknowledged as completed, in
  // order (a program whose ack came before the program itself counts once
  // the program is here).
  interpreter::Program executed(const std::string& vehicle_id) const;

  // One line per interpreter and per vehicle: the picture right now.
  std::vector<std::string> summary() const;

 private:
  // False when `id` breaks the id rule; the first time, `lines` gets a line saying so.
  bool good_id(const std::string& id, const char* what, std::vector<std::string>* lines);
  std::string describe_state(const msg::InterpreterState& s) const;
  std::string describe_status(const msg::VehicleStatus& s) const;

  std::map<std::string, VehicleView> vehicles_;
  std::map<std::string, msg::InterpreterState> states_;
  std::map<std::string, ProgramView> programs_;
  std::vector<msg::Signal> signals_;
  std::map<std::string, std::vector<std::string>> vocabularies_;
  std::map<std::string, std::string> last_seen_;         // camera → last gesture shown
  std::map<std::string, std::string> last_status_line_;  // vehicle → mode/program/command
  std::map<std::string, std::string> last_state_line_;   // interpreter → its last line
  std::set<std::string> bad_ids_;  // said once each
  std::uint64_t frames_ = 0;
};

const char* mode_name(msg::VehicleMode mode);
const char* ack_name(msg::AckKind kind);

}  // namespace afeis::services
