// The simulated vehicle: an Adapter with a simple kinematic model (constant
// rates, no inertia, no current), believable enough for demos and for
// testing the executor and the services. A better model can replace the
// private part without touching the Adapter interface.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "afeis/vehicle/adapter.hpp"

namespace afeis::vehicle {

struct SimConfig {
  double speed = 0.5;             // horizontal: FORWARD ... RIGHT, GOTO, CIRCLE [m/s]
  double vertical_speed = 0.3;    // UP, DOWN, SURFACE, GOTO [m/s]
  double yaw_rate = 30.0;         // TURN_*, GOTO, CIRCLE [deg/s]
  double max_depth = 100.0;       // DOWN/UP argument maximum and the depth limit [m]
  double max_distance = 100.0;    // FORWARD/BACK/LEFT/RIGHT argument maximum [m]
  double battery_drain = 1.0 / (4.0 * 3600.0);  // battery used per simulated second [1/s]: 4 h
  double photo_s = 0.5;           // one SNAPSHOT; also the shortest interval [s]
  std::map<std::string, Location> locations = {{"LOC1", {10.0, 0.0, 2.0}},
                                               {"LOC2", {0.0, 10.0, 5.0}}};
  double time_scale = 1.0;        // simulated seconds per second of step(dt) [-]
  FollowConfig follow;            // FOLLOW's servo (docs/follow.md)
};

// Rates and limits > 0, location depths within [0, max_depth], location names
// non-empty. The error names the field: "sim: speed must be > 0 m/s, got 0".
Status check_sim_config(const SimConfig& config);

// The model, command by command (t: simulated time; rates from SimConfig):
// - FORWARD/BACK/LEFT/RIGHT d: straight at `speed`, relative to the heading,
//   heading unchanged; d / speed.
// - UP/DOWN d, SURFACE: at `vertical_speed`. Depth limits: a DOWN that would
//   go below max_depth, or an UP above the surface, moves to the limit, stops
//   there and FAILS ("reached the maximum depth 100 m, 2 m short"): the
//   vehicle did not do what the diver asked, so the program must not go on
//   as if it had. SURFACE always ends at depth 0.
// - TURN_LEFT/TURN_RIGHT a: at `yaw_rate`; a / yaw_rate.
// - HOVER t: holds t.
// - FOLLOW t: the visual servo (follow.hpp) on the hands given to on_hand():
//   its setpoint is integrated into the pose every step (yaw rate at most
//   `yaw_rate`, surge at most `speed` along the heading, heave at most
//   `vertical_speed`, depth kept in [0, max_depth]); done after t. FOLLOW
//   alone runs until stop(), reported as Progress::until_stopped. No hand
//   for follow.lost_after_s: the vehicle holds and FOLLOW FAILS ("lost the
//   diver: no hand seen for 3 s").
// - SNAPSHOT: one photo, photo_s; `snapshots` counts it when it ends.
//   SNAPSHOT i (i > 0): the same photo, then one every max(i, photo_s)
//   seconds while the vehicle does other things, until SNAPSHOT 0,
//   end_program() or an empty battery. SNAPSHOT 0 ends at once.
// - CIRCLE r (default 1): one clockwise circle starting tangent to the
//   heading, centre r to the right; at min(speed, yaw_rate * r); ends at the
//   start position and heading.
// - GOTO LOCn, RETURN: turn towards the target at yaw_rate, then straight at
//   `speed`, changing depth at `vertical_speed` meanwhile. RETURN's target is
//   where the vehicle was at the last begin_program() (the start position
//   until one).
// - Battery: drains `battery_drain` per simulated second, moving or not. At 0
//   the fault "battery empty" is set, the running command fails with that
//   reason, start() refuses.
// A command that finishes part-way through a step spends the rest of that
// step holding; the next command moves from the step after its start().
class SimVehicle : public Adapter {
 public:
  // An invalid `config` (see check_sim_config) is replaced field by field by
  // the defaults.
  explicit SimVehicle(SimConfig config = {});

  Capabilities capabilities() const override { return capabilities_; }
  void on_hand(const HandSighting& sighting) override;
  void begin_program() override;
  void end_program() override;
  // Errors: a command the capabilities refuse ("argument 1 is 120 m, above
  // the maximum 100 m"), an empty battery ("battery empty").
  Status start(const interpreter::Command& command) override;
  Progress step(double dt_s) override;
  void stop() override;
  void feedback(Feedback kind) override { feedback_.push_back(kind); }
  VehicleState state() const override { return state_; }

  // Every feedback() call, in order.
  const std::vector<Feedback>& feedback_log() const { return feedback_; }
  // Simulated time since construction [s].
  double sim_time() const { return time_s_; }
  // The configuration in use (after defaults replaced invalid fields).
  const SimConfig& config() const { return config_; }

 private:
  enum class Op { kTranslate, kVertical, kTurn, kHold, kPhoto, kCircle, kGoto, kFollow };
  struct Task {
    Op op = Op::kHold;
    double remaining = 0.0;   // kTurn [deg]; kHold, kPhoto, kFollow [s]; kCircle [rad]
    double sign = 1.0;        // kTurn: +1 right, -1 left
    bool forever = false;     // kFollow: without a time
    double interval = 0.0;    // kPhoto: > 0 starts interval photos when it ends [s]
    Location target;          // kTranslate (x, y), kVertical (depth), kGoto (all)
    std::string limit_reason; // kVertical: the asked depth lies past a limit; fails with this on arrival
    double end_heading = 0.0; // kTurn, kCircle [deg]
    Location centre;          // kCircle (x, y)
    Location origin;          // kCircle: start position (x, y)
    double radius = 0.0;      // kCircle [m]
    double rate = 0.0;        // kCircle [rad/s]
  };

  // Advances `task` by `dt` simulated seconds; returns its progress.
  Progress advance(Task& task, double dt);

  SimConfig config_;
  Capabilities capabilities_;
  VehicleState state_;
  std::optional<Task> task_;
  Progress last_{Progress::Kind::kDone, {}, false};
  FollowServo servo_;
  Location home_;                 // RETURN's target
  double interval_s_ = 0.0;       // interval photos: 0 off [s]
  double interval_timer_s_ = 0.0; // since the last interval photo [s]
  double time_s_ = 0.0;
  std::vector<Feedback> feedback_;
};

// The simulated vehicle behind the Adapter interface.
std::unique_ptr<Adapter> make_sim(SimConfig config = {});

}  // namespace afeis::vehicle
