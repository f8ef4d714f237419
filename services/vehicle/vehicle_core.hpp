// The vehicle service's decisions, without DDS: which programs are ours,
// which were run already (the program journal), which are stale, ABORT, the
// queue (the executor on the adapter), every ack, when the capabilities are
// published again, and which photos the recognizer is asked to save. The shell
// (vehicle_service.cpp) feeds it programs and signals and publishes its acks,
// status, capabilities and snapshot requests; tests drive it with plain
// values and their own dt.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "afeis/interpreter/interpreter.hpp"
#include "afeis/interpreter/program.hpp"
#include "afeis/vehicle/adapter.hpp"
#include "afeis/vehicle/executor.hpp"
#include "afeis/vehicle/journal.hpp"
#include "plain_types.hpp"
#include "vehicle_settings.hpp"

namespace afeis::services {

// A program on vehicle/programs.
struct ProgramInput {
  std::string vehicle_id;  // ours, kAllVehicles, or another's (ignored)
  std::string program_id;
  bool abort = false;
  std::int64_t stamp_ns = 0;  // when it was sent [ns since the epoch]
  interpreter::Program program;
};

// A frame on gesture/frames, as FOLLOW needs it.
struct FrameInput {
  std::string source_id;      // the camera / recognizer
  std::int64_t stamp_ns = 0;  // capture time [ns since the epoch]
  int x = 0, y = 0, width = 0, height = 0;  // the hand's box [px]; all 0: no hand
  int image_width = 0, image_height = 0;    // the frame [px]
};

// An ack to publish on vehicle/acks.
struct AckOutput {
  std::string program_id;  // "" for signal feedback
  AckKind kind = AckKind::kAccepted;
  int command_index = -1;  // 0-based; -1 when no command is concerned
  std::string reason;
};

// A photo the adapter took, for vehicle/snapshots: the recognizer that reads
// this vehicle's camera saves the frame.
struct SnapshotOutput {
  int number = 0;          // the vehicle's photo count with this photo: 1, 2, 3 ...
  std::string program_id;  // the program that took it; "" none
  int command_index = -1;  // its command, from 0; -1 none
};

// What vehicle/status says.
struct StatusOutput {
  vehicle::VehicleState state;
  VehicleMode mode = VehicleMode::kIdle;
  std::string program_id;  // running; "" none
  int command_index = -1;
  std::string command_name;
};

class VehicleCore {
 public:
  // The adapter must match settings.adapter; the journal is opened at settings.journal_path().
  VehicleCore(VehicleSettings settings, std::unique_ptr<vehicle::Adapter> adapter, vehicle::ProgramJournal journal);

  // After a restart, at `now_ns` [ns since the epoch]: the programs the
  // journal holds as accepted but not finished were interrupted; each is
  // acked ABORTED and recorded done, never run again. The lines the journal
  // skipped are logged; when there are any, every program sent before
  // `now_ns` is refused (one of them may be an id the journal lost).
  void start(std::int64_t now_ns);
  // A program arrived at `now_ns` [ns since the epoch]. Another vehicle's is
  // ignored; one run already is ignored (once logged); one the journal cannot
  // vouch for (start) is rejected; one older than
  // max_program_age_s is rejected as stale; ABORT stops everything and holds
  // (acked COMPLETED "stopped and holding"); else it is queued (acked
  // ACCEPTED, or REJECTED with the executor's reason).
  void on_program(const ProgramInput& p, std::int64_t now_ns);
  // A signal of the interpreter: the adapter signs accepted or rejected ones
  // to the diver, and a FEEDBACK ack says so.
  void on_signal(interpreter::Disposition disposition, std::int64_t index, const std::string& gesture);
  // A frame of a camera arrived at `now_ns` [ns since the epoch]. Those of
  // the followed camera (settings follow_camera; "": the first camera heard)
  // with a hand go to the adapter, FOLLOW's input (docs/follow.md); the
  // others are ignored, another camera logged once.
  void on_frame(const FrameInput& f, std::int64_t now_ns);
  // Steps the vehicle by `dt_s` [s].
  void tick(double dt_s);
  // The service is stopping: everything running or queued is aborted.
  void stop(const std::string& reason);

  // The acks produced since the last call, in order.
  std::vector<AckOutput> take_acks();
  // The photos the adapter took since the last call, in order: one per photo
  // its state().snapshots grew by during tick(), each with the program and
  // command that ran then. At most kMaxSnapshotBurst per tick; beyond that
  // (a count that jumps, as an adapter's camera counter can) only the newest
  // are requested, with a warning.
  std::vector<SnapshotOutput> take_snapshot_requests();
  static constexpr int kMaxSnapshotBurst = 16;
  // The adapter's capabilities when they differ from those returned last
  // (the first call: always), for vehicle/capabilities; a change is logged
  // with the commands added, removed and changed. nullopt: no change.
  std::optional<vehicle::Capabilities> take_capabilities();
  StatusOutput status() const;
  const VehicleSettings& settings() const { return s_; }

 private:
  void report(const vehicle::ExecEvent& e);
  void ack(const std::string& program_id, AckKind kind, int command_index, const std::string& reason);
  void record_done(const std::string& program_id);
  // Requests a photo for each one the adapter's count grew by, for the command that ran.
  void note_snapshots(const std::string& program_id, int command_index);

  VehicleSettings s_;
  std::unique_ptr<vehicle::Adapter> adapter_;
  vehicle::Executor executor_;
  vehicle::ProgramJournal journal_;
  bool held_ = false;
  std::int64_t distrust_before_ns_ = 0;  // programs sent before: refused (start)
  std::set<std::string> reported_seen_;
  std::vector<AckOutput> acks_;
  std::optional<vehicle::Capabilities> published_;  // returned last by take_capabilities
  int snapshots_ = 0;                                // the adapter's count at the last tick
  std::vector<SnapshotOutput> snapshot_requests_;
  std::string followed_;                 // the camera FOLLOW follows ("" until one is chosen)
  std::set<std::string> ignored_cameras_;  // logged once each
};

// The adapters this build hosts (add a robot here): checks that
// `settings.adapter` names one and that its own settings are valid.
Status check_adapter(const VehicleSettings& settings);
// Creates the adapter `settings.adapter` names (after check_adapter).
Result<std::unique_ptr<vehicle::Adapter>> make_adapter(const VehicleSettings& settings);

}  // namespace afeis::services
