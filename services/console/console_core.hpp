// The console's core: the topside's picture of the whole system, built from
// every topic's samples: what each camera sees, what the diver has entered,
// every vehicle's status and liveliness, programs and acks. No DDS entity:
// the Observer (observer.hpp) feeds it from the topics; tests feed it samples.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "afeis/interpreter/program.hpp"
#include "afeis/msg/afeis.h"
#include "afeis/vehicle/adapter.hpp"

namespace afeis::services {

// One point of a vehicle's way: its status at `stamp_ns`.
struct TrackPoint {
  std::int64_t stamp_ns = 0;
  double depth = 0, x = 0, y = 0;
};

struct VehicleView {
  std::string id;
  std::string kind;  // its adapter, from its capabilities ("" before them)
  std::optional<vehicle::Capabilities> capabilities;
  std::optional<msg::VehicleStatus> status;  // the last one
  bool alive = false;
  std::vector<std::string> completed, aborted, rejected;  // program ids, in ack order
  int feedback = 0;  // ACK_FEEDBACK acks seen
  int writers_removed = 0;  // its status writer was removed (the process left or its lease ran out)
  std::int64_t lost_ns = 0;  // when it was last seen lost (console clock); 0 while alive
  // Its way since it appeared, oldest first: a point every 0.5 s at most;
  // when kMaxTrack are kept every other one is dropped, so the whole dive
  // stays, at half the resolution.
  std::vector<TrackPoint> track;
  static constexpr std::size_t kMaxTrack = 600;
};

// Something an operator must see: kept in a list (newest last).
struct Alert {
  std::int64_t stamp_ns = 0;  // console clock
  bool alarm = false;         // an alarm (vehicle lost, ABORT, fault), else a warning
  std::string text;
};

// A camera: its model, its last frame and its last preview picture.
struct CameraView {
  std::string model;  // "<file> (<N> bytes)", "" before the vocabulary
  std::uint64_t frames = 0;
  std::optional<msg::GestureFrame> frame;     // the last one
  std::optional<msg::CameraPreview> preview;  // the last one
  std::uint64_t previews = 0;                 // previews received
};

struct ProgramView {
  msg::Program program;
  std::map<std::string, std::vector<msg::AckKind>> acks;  // vehicle → acks, in order
  std::vector<msg::ProgramAck> ack_log;                   // every ack, in arrival order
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
  std::vector<std::string> on_preview(const msg::CameraPreview& p);
  std::vector<std::string> on_keymaps(const msg::KeymapSet& k);

  const std::map<std::string, VehicleView>& vehicles() const { return vehicles_; }
  const std::map<std::string, msg::InterpreterState>& interpreters() const { return states_; }
  const std::map<std::string, ProgramView>& programs() const { return programs_; }
  const std::vector<msg::Signal>& signals() const { return signals_; }
  // Per camera: the gesture names.
  const std::map<std::string, std::vector<std::string>>& vocabularies() const { return vocabularies_; }
  std::uint64_t frames() const { return frames_; }
  const std::map<std::string, CameraView>& cameras() const { return cameras_; }
  // Per interpreter: its keymap set (afeis/keymaps).
  const std::map<std::string, msg::KeymapSet>& keymaps() const { return keymaps_; }
  // Program ids in arrival order.
  const std::vector<std::string>& program_order() const { return program_order_; }
  // Oldest first; at most kMaxAlerts (the oldest are dropped).
  const std::deque<Alert>& alerts() const { return alerts_; }
  static constexpr std::size_t kMaxAlerts = 100;
  // Counts the samples that changed the picture: a view redraws when it moved.
  std::uint64_t version() const { return version_; }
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
  void alert(bool alarm, std::string text);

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
  std::map<std::string, CameraView> cameras_;
  std::map<std::string, msg::KeymapSet> keymaps_;
  std::vector<std::string> program_order_;
  std::deque<Alert> alerts_;
  std::uint64_t version_ = 0;
};

const char* mode_name(msg::VehicleMode mode);
const char* ack_name(msg::AckKind kind);

}  // namespace afeis::services
