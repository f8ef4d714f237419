// The vehicle adapter: what the vehicle service needs from a robot. One
// adapter class per robot kind (vehicle_adapters/<kind>/); the service
// (services/vehicle) owns the DDS side, the program queue and the journal,
// and drives the adapter through this interface only. Plain C++: no DDS.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "afeis/common/result.hpp"
#include "afeis/vehicle/follow.hpp"
#include "afeis/interpreter/program.hpp"

namespace afeis::vehicle {

// One argument position of a command.
struct ArgumentSpec {
  std::string unit;                // "m", "deg", "s"; "" for a named value
  double min = 0.0;                // numbers: allowed range [min, max]
  double max = 0.0;
  std::vector<std::string> names;  // allowed named values (PARAM); empty: a number
};

// A command the vehicle accepts.
struct CommandSpec {
  std::string name;                // e.g. "DOWN"
  int min_args = 0;
  int max_args = 0;
  std::vector<ArgumentSpec> args;  // one per position, max_args of them
  std::string description;
};

// What a vehicle accepts. It may change while the vehicle runs (a real
// vehicle offers GOTO only while it has a position estimate): readers use the
// newest.
struct Capabilities {
  std::string kind;                // the adapter: "sim", "mavlink", ...
  std::vector<CommandSpec> commands;
};

// Field by field, in order (so a reordered command list differs): whether a
// vehicle's capabilities changed and must be published again.
inline bool operator==(const ArgumentSpec& a, const ArgumentSpec& b) {
  return a.unit == b.unit && a.min == b.min && a.max == b.max && a.names == b.names;
}
inline bool operator!=(const ArgumentSpec& a, const ArgumentSpec& b) { return !(a == b); }
inline bool operator==(const CommandSpec& a, const CommandSpec& b) {
  return a.name == b.name && a.min_args == b.min_args && a.max_args == b.max_args && a.args == b.args &&
         a.description == b.description;
}
inline bool operator!=(const CommandSpec& a, const CommandSpec& b) { return !(a == b); }
inline bool operator==(const Capabilities& a, const Capabilities& b) {
  return a.kind == b.kind && a.commands == b.commands;
}
inline bool operator!=(const Capabilities& a, const Capabilities& b) { return !(a == b); }

// Checks `program` against `capabilities`: every command known, its argument
// count in range, each number finite, within its range and of the right type,
// each name allowed. Stops at the first broken rule; the error names the
// command's 1-based index, the command and the rule, e.g.
//   "command 2 (DOWN 120): argument 1 is 120 m, above the maximum 100 m"
//   "command 1 (JUMP): the vehicle has no command JUMP"
// An empty program passes.
Status check_program(const Capabilities& capabilities, const interpreter::Program& program);

// The same rules for one command; the error is the rule alone, without the
// "command N (...)" prefix, e.g. "argument 1 is 120 m, above the maximum 100 m".
Status check_command(const Capabilities& capabilities, const interpreter::Command& command);

// A command as a person writes it: "DOWN 1.5", "GOTO LOC1", "SURFACE".
std::string command_text(const interpreter::Command& command);

// What the vehicle is doing, as the status topic reports it.
struct VehicleState {
  double x = 0.0;        // north of the start [m]
  double y = 0.0;        // east of the start [m]
  double depth = 0.0;    // below the surface [m], >= 0
  double heading = 0.0;  // [deg], 0 north, clockwise, [0, 360)
  double battery = 1.0;  // [0, 1]
  int snapshots = 0;     // photos taken since start
  std::vector<std::string> faults;
};

// A place GOTO can go to, in the frame of VehicleState.
struct Location {
  double x = 0.0;      // north of the start [m]
  double y = 0.0;      // east of the start [m]
  double depth = 0.0;  // [m]
};

// A line the adapter wants in the service's log: what its robot said (an
// autopilot's STATUSTEXT), a connection lost or back.
struct AdapterLog {
  enum class Level { kInfo, kWarning, kError };
  Level level = Level::kInfo;
  std::string text;
};

// How a command is getting on.
struct Progress {
  enum class Kind { kRunning, kDone, kFailed };
  Kind kind = Kind::kRunning;
  std::string reason;    // kFailed: why, for the ack
  // kRunning only: the command never ends by itself (FOLLOW without a time
  // runs "until the next program or ABORT"). The executor ends it with stop()
  // when another program is waiting, counts it as done and goes on.
  bool until_stopped = false;
};

// A short sign to the diver that the system heard them: a real vehicle
// flashes its lights or makes a small motion; the simulator records it.
enum class Feedback {
  kSignalAccepted,       // a signal became part of a statement
  kSignalRejected,       // a signal broke a rule; the statement was dropped
  kProgramAccepted,      // a program was accepted and will run
  kProgramRejected,      // a program was refused (capabilities, ranges)
};

// Called from the vehicle service's control thread only; no method blocks or
// throws. The usual driver is afeis::vehicle::Executor (executor.hpp), which
// calls begin_program(), start() per command, step() every tick, stop() and
// end_program() as described below.
class Adapter {
 public:
  virtual ~Adapter() = default;

  // The commands this vehicle accepts now, with argument counts, ranges and
  // units. May change from call to call (a command offered only while the
  // robot can do it); the executor checks each program against them as they
  // are when it is submitted, and the service publishes them again when they
  // change.
  virtual Capabilities capabilities() const = 0;

  // A program is about to run its first command. Adapters that keep
  // per-program state reset it here; the simulator records the position
  // RETURN goes back to. Default: nothing.
  virtual void begin_program() {}

  // The program begun last has ended (completed, failed or aborted); things
  // that last "for the rest of the program" (SNAPSHOT with an interval) end
  // here. Default: nothing.
  virtual void end_program() {}

  // Starts `command` (already checked against capabilities()). Replaces a
  // command still running (the executor does that only after stop()). An
  // error (e.g. the battery is empty) means the command did not start; its
  // message says why without naming the command (the caller does).
  virtual Status start(const interpreter::Command& command) = 0;

  // Advances the vehicle by `dt_s` seconds of real time and reports on the
  // command started last: kRunning while it runs, then kDone or kFailed, and
  // the same again on every later call until the next start(). Before any
  // start(): kDone. Called about 20 times a second, also when idle (a
  // hovering vehicle still drifts, uses battery, takes interval photos, ...).
  // A dt_s that is negative or not finite counts as 0.
  virtual Progress step(double dt_s) = 0;

  // The pre-empting stop (ABORT): halts all motion at once and holds
  // position. A command still running ends: later step() calls report
  // kFailed "stopped" until the next start(). Program-wide settings (SNAPSHOT
  // interval) stay until end_program(); ABORT is stop() then end_program().
  // Safe to call at any time, also when idle.
  virtual void stop() = 0;

  // Signs `kind` to the diver; never fails (a vehicle that cannot sign
  // ignores it).
  virtual void feedback(Feedback kind) = 0;

  virtual VehicleState state() const = 0;

  // The diver's hand in a frame of the followed camera (the vehicle service
  // passes every frame of that camera in which the glove was found, newest
  // last): FOLLOW's input (follow.hpp, docs/follow.md). Frames without a
  // hand are not passed; their absence is what FOLLOW times out on.
  // Default: ignored (an adapter without FOLLOW).
  virtual void on_hand(const HandSighting& sighting) { (void)sighting; }

  // The lines logged since the last call, oldest first; the vehicle service
  // writes them to its log after each step(). Default: none.
  virtual std::vector<AdapterLog> take_log() { return {}; }
};

}  // namespace afeis::vehicle
