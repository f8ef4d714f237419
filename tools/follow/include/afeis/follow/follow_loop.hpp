// FOLLOW's closed loop in one process and in simulated time (docs/follow.md,
// "The closed loop in simulation"): the synthetic diver's hand swims a path
// in the world; the synthetic camera on the simulated vehicle renders it as
// seen from the vehicle's pose; the recognizer's segmentation finds the
// glove's box; the box goes to the simulated vehicle, which runs a program
// (task 7's SNAPSHOT 1; FOLLOW) through the executor and moves. No DDS: the
// DDS path is the vehicle service's (gesture/frames -> VehicleCore::on_frame).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "afeis/common/result.hpp"
#include "afeis/interpreter/program.hpp"
#include "afeis/vehicle/sim.hpp"

namespace afeis::follow {

// Where the diver's hand is at time t, in the vehicle's world frame
// (VehicleState: x north, y east of the vehicle's start, depth).
struct Waypoint {
  double t_s = 0.0;    // [s]
  double x = 0.0;      // north [m]
  double y = 0.0;      // east [m]
  double depth = 0.0;  // [m]
};

// A swim: straight lines between waypoints at their times, still after the last.
struct DiverPath {
  std::string name;
  std::vector<Waypoint> points;  // t_s increasing; at least one
  Waypoint at(double t_s) const;
};

// The paths of the follow table (tools/follow): the diver starts 0.9 m ahead
// of the vehicle at 2 m depth and swims at about 0.1 m/s
//   sideways:  2.5 m to the east and back
//   away:      to 2.6 m ahead and back
//   diagonal:  1.5 m east, 1 m further, 1 m deeper, and back
//   around:    a quarter circle round the vehicle's start, 1.2 m out, and back
std::vector<DiverPath> standard_paths();

struct LoopConfig {
  double duration_s = 50.0;  // simulated [s]
  double fps = 10.0;         // camera frames per simulated second
  double step_s = 0.05;      // the vehicle's step, as the service's tick [s]
  double latency_s = 0.1;    // capture to on_hand(): segmentation and DDS [s]
  int width = 320, height = 240;  // the camera [px]
  std::uint64_t seed = 1;    // the scene (water, background, light, glove) and sensor noise
  // The hand shape the diver holds up: spread, which keymaps/field leaves
  // empty, so the interpreter ignores it while FOLLOW runs.
  std::string gesture = "spread";
  double start_depth = 2.0;  // the vehicle's, at (0, 0), heading north [m]
  vehicle::SimConfig sim;
  // Run this instead of FOLLOW; the control run is {SNAPSHOT 1, HOVER t}:
  // station kept, the diver let go.
  interpreter::Program program;  // empty: task 7's {SNAPSHOT 1, FOLLOW}
};

struct LoopResult {
  int frames = 0;
  int frames_with_hand = 0;       // the segmentation found the glove
  double in_view() const { return frames ? static_cast<double>(frames_with_hand) / frames : 0.0; }
  // Camera to hand, every frame [m].
  double min_distance = 0.0, max_distance = 0.0, mean_distance = 0.0;
  int frames_in_band = 0;         // distance within [band_lo, band_hi]
  double band_lo = 0.5, band_hi = 1.5;
  double in_band() const { return frames ? static_cast<double>(frames_in_band) / frames : 0.0; }
  // The program's end: "" still running at duration_s (FOLLOW without a
  // time), else the executor's last event, e.g. "completed follow" or
  // "failed follow #1: command 2 (FOLLOW): lost the diver: no hand seen for 3 s".
  std::string ended;
  double vehicle_travel = 0.0;    // horizontal path length of the vehicle [m]
};

// The synthetic camera on the vehicle with the recognizer's segmentation
// behind it: renders the diver's hand as seen from a vehicle pose and finds
// the glove's box, as `afeis recognizer` would on a real camera. One scene
// (water, background, light, glove: from `config.seed`) for all its frames.
class DiverCamera {
 public:
  // Errors: an unknown gesture.
  static Result<std::unique_ptr<DiverCamera>> create(const LoopConfig& config);
  ~DiverCamera();

  struct Shot {
    bool found = false;       // the segmentation found the glove
    int x = 0, y = 0, width = 0, height = 0;  // its box [px]
    double distance = 0.0;    // camera to hand [m]
  };
  // The frame at time `t_s` of a camera on a vehicle at `pose` (looking
  // along its heading, level) with the hand at `hand`. Errors: the renderer's.
  Result<Shot> shoot(const vehicle::VehicleState& pose, const Waypoint& hand, double t_s);
  int width() const;
  int height() const;

 private:
  DiverCamera() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Runs the loop for `path`. Errors: an unknown gesture, a program the
// simulated vehicle refuses, a renderer failure; each names its cause.
Result<LoopResult> run_follow_loop(const LoopConfig& config, const DiverPath& path);

}  // namespace afeis::follow
