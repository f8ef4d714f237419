// FOLLOW's visual servo, written once for every adapter (docs/follow.md):
// from the newest hand box the recognizer found in the followed camera's
// frame, a body-frame setpoint that keeps the box at the image centre (yaw
// and heave) and at a set apparent height (surge). Plain arithmetic on the
// adapter's own clock: no DDS, no camera, no robot.
#pragma once

#include "afeis/common/result.hpp"

namespace afeis::vehicle {

// One frame of the followed camera in which the diver's glove was found.
struct HandSighting {
  int x = 0, y = 0, width = 0, height = 0;  // the hand's box [px], x from the left, y from the top
  int image_width = 0, image_height = 0;    // the frame [px]
  double age_s = 0.0;                       // how long ago the frame was captured when it is given [s], >= 0
};

struct FollowConfig {
  double target_height = 0.25;  // box height to keep, share of the image height (0, 1)
  double yaw_gain = 60.0;       // [deg/s] per unit of horizontal error (-1: the left edge, +1: the right)
  double heave_gain = 0.4;      // [m/s] per unit of vertical error (-1: the top edge, +1: the bottom)
  double surge_gain = 0.8;      // [m/s] per unit of size error (target - height) / target
  double dead_band = 0.05;      // errors within ±dead_band command nothing on their axis [-]
  double max_yaw_rate = 30.0;   // [deg/s]
  double max_heave = 0.3;       // [m/s]
  double max_surge = 0.4;       // [m/s], ahead and back
  double coast_s = 0.5;         // the last setpoint is kept this long after the last sighting, then zero [s]
  double lost_after_s = 3.0;    // no sighting this long: the diver is lost [s]
};

// Ranges: gains >= 0, limits > 0, target_height in (0, 1), dead_band in
// [0, 0.5), 0 <= coast_s <= lost_after_s, lost_after_s > 0. The error names
// the field: "follow: lost_after_s must be > 0 s, got 0".
Status check_follow_config(const FollowConfig& config);

// What the vehicle should do now, in its body frame.
struct FollowSetpoint {
  double surge = 0.0;     // ahead [m/s]; negative: back
  double heave = 0.0;     // down [m/s] (depth grows); negative: up
  double yaw_rate = 0.0;  // clockwise seen from above, to the right [deg/s]
};

class FollowServo {
 public:
  explicit FollowServo(FollowConfig config = {}) : c_(config) {}

  // FOLLOW begins at `now_s` (the adapter's clock [s]): the lost clock starts
  // here, so the diver has lost_after_s to be seen.
  void start(double now_s);
  // A frame with the hand, received at `now_s`; one older than the newest
  // already taken (by its capture time), or with an empty box or image, is
  // ignored.
  void on_hand(const HandSighting& sighting, double now_s);

  struct Output {
    FollowSetpoint setpoint;  // zero when the hand is not in sight (hold station)
    bool in_sight = false;    // a sighting within coast_s
    bool lost = false;        // no sighting for lost_after_s: the caller ends FOLLOW
    double unseen_s = 0.0;    // since the last sighting (or start) [s]
  };
  // The setpoint at `now_s`. The control law, per axis (e: the error,
  // dead(e) = 0 within ±dead_band, else e moved towards 0 by dead_band):
  //   yaw_rate = clamp(yaw_gain * dead(ex))      ex = (box centre x - W/2) / (W/2)
  //   heave    = clamp(heave_gain * dead(ey))    ey = (box centre y - H/2) / (H/2)
  //   surge    = clamp(surge_gain * dead(es))    es = (target_height - box height / H) / target_height
  // so a box right of centre turns right, below centre goes down, smaller
  // than the target goes ahead.
  Output update(double now_s) const;

  const FollowConfig& config() const { return c_; }

 private:
  FollowConfig c_;
  double start_s_ = 0.0;
  bool seen_ = false;
  double seen_s_ = 0.0;  // capture time of the newest sighting [s]
  FollowSetpoint last_;  // its setpoint
};

}  // namespace afeis::vehicle
