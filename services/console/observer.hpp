// The topside's picture of the whole system, built from every topic: what
// each camera sees, what the diver has entered, every vehicle's status and
// liveliness, programs and acks. The console prints it; `afeis demo` and the
// integration tests read it. Works whenever it starts: the durable topics
// (vocabulary, state, programs, capabilities) bring it up to date.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "afeis/interpreter/program.hpp"
#include "afeis/msg/afeis.h"
#include "node.hpp"
#include "afeis/vehicle/adapter.hpp"

namespace afeis::services {

struct VehicleView {
  std::string id;
  std::optional<vehicle::Capabilities> capabilities;
  std::optional<msg::VehicleStatus> status;  // the last one
  bool alive = false;
  std::vector<std::string> completed, aborted, rejected;  // program ids, in ack order
  int feedback = 0;  // ACK_FEEDBACK acks seen
};

struct ProgramView {
  msg::Program program;
  std::map<std::string, std::vector<msg::AckKind>> acks;  // vehicle → acks, in order
};

class Observer {
 public:
  // Opens a reader on every topic of `node` (which must outlive it).
  static Result<std::unique_ptr<Observer>> create(Node& node);

  // Takes everything available; returns one line per news item, for a
  // person ("vehicle sim-1: EXECUTING interpreter/1 command 2 DOWN, depth 1.20 m").
  std::vector<std::string> poll();

  const std::map<std::string, VehicleView>& vehicles() const { return vehicles_; }
  const std::map<std::string, msg::InterpreterState>& interpreters() const { return states_; }
  const std::map<std::string, ProgramView>& programs() const { return programs_; }
  const std::vector<msg::Signal>& signals() const { return signals_; }
  // Per camera: the gesture names and the last class it reported.
  const std::map<std::string, std::vector<std::string>>& vocabularies() const { return vocabularies_; }
  std::uint64_t frames() const { return frames_; }
  // The commands of the programs `vehicle_id` acknowledged as completed, in
  // order (a program whose ack came before the program itself counts once
  // the program is here).
  interpreter::Program executed(const std::string& vehicle_id) const;

  // One line per interpreter and per vehicle: the picture right now.
  std::vector<std::string> summary() const;

 private:
  explicit Observer(Node& node) : node_(node) {}
  std::string describe_state(const msg::InterpreterState& s) const;
  std::string describe_status(const msg::VehicleStatus& s) const;

  Node& node_;
  Reader<msg::GestureFrame>* frames_in_ = nullptr;
  Reader<msg::GestureVocabulary>* vocabulary_in_ = nullptr;
  Reader<msg::Signal>* signals_in_ = nullptr;
  Reader<msg::InterpreterState>* state_in_ = nullptr;
  Reader<msg::Program>* programs_in_ = nullptr;
  Reader<msg::VehicleCapabilities>* capabilities_in_ = nullptr;
  Reader<msg::VehicleStatus>* status_in_ = nullptr;
  Reader<msg::ProgramAck>* acks_in_ = nullptr;

  std::map<std::string, VehicleView> vehicles_;
  std::map<std::string, msg::InterpreterState> states_;
  std::map<std::string, ProgramView> programs_;
  std::vector<msg::Signal> signals_;
  std::map<std::string, std::vector<std::string>> vocabularies_;
  std::map<std::string, std::string> last_seen_;  // camera → last gesture shown
  std::map<eprosima::fastdds::dds::InstanceHandle_t, std::string> publication_vehicle_;
  std::map<std::string, std::string> last_status_line_;  // vehicle → mode/program/command
  std::map<std::string, std::string> last_state_line_;   // interpreter → its last line
  std::uint64_t frames_ = 0;
};

const char* mode_name(msg::VehicleMode mode);
const char* ack_name(msg::AckKind kind);

}  // namespace afeis::services
