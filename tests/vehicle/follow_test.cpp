// FOLLOW's visual servo on its own: the signs of each axis, the dead band,
// the limits, coasting and the timeout, with the numbers of the control law
// (follow.hpp) worked out by hand for a 640 x 480 frame.
#include <gtest/gtest.h>

#include "afeis/vehicle/follow.hpp"

namespace afeis::vehicle {
namespace {

// A box centred at (cx, cy), h px high and 2h/3 wide, in a 640 x 480 frame.
HandSighting box(int cx, int cy, int h, double age_s = 0.0) {
  return HandSighting{cx - h / 3, cy - h / 2, 2 * h / 3, h, 640, 480, age_s};
}

FollowSetpoint after(const HandSighting& s, FollowConfig c = {}) {
  FollowServo servo(c);
  servo.start(10.0);
  servo.on_hand(s, 10.1);
  return servo.update(10.2).setpoint;
}

TEST(FollowServoTest, ACentredBoxAtTheTargetSizeCommandsNothing) {
  const FollowSetpoint sp = after(box(320, 240, 120));  // 120 / 480 = the target 0.25
  EXPECT_EQ(sp.yaw_rate, 0.0);
  EXPECT_EQ(sp.heave, 0.0);
  EXPECT_EQ(sp.surge, 0.0);
}

TEST(FollowServoTest, ABoxLeftOfCentreTurnsLeftAndRightOfCentreTurnsRight) {
  // ex = (160 - 320) / 320 = -0.5; less the dead band 0.05: -0.45 x 60 deg/s.
  EXPECT_DOUBLE_EQ(after(box(160, 240, 120)).yaw_rate, -27.0);
  EXPECT_DOUBLE_EQ(after(box(480, 240, 120)).yaw_rate, 27.0);
}

TEST(FollowServoTest, ABoxBelowCentreGoesDownAndAboveGoesUp) {
  // ey = (360 - 240) / 240 = 0.5 -> 0.45 x 0.4 m/s down.
  EXPECT_DOUBLE_EQ(after(box(320, 360, 120)).heave, 0.18);
  EXPECT_DOUBLE_EQ(after(box(320, 120, 120)).heave, -0.18);
}

TEST(FollowServoTest, ASmallBoxGoesAheadAndALargeOneBacksOff) {
  // 60 px: es = (0.25 - 0.125) / 0.25 = 0.5 -> 0.45 x 0.8 = 0.36 m/s ahead.
  EXPECT_DOUBLE_EQ(after(box(320, 240, 60)).surge, 0.36);
  // 150 px: es = (0.25 - 0.3125) / 0.25 = -0.25 -> -0.2 x 0.8 = 0.16 m/s back.
  EXPECT_NEAR(after(box(320, 240, 150)).surge, -0.16, 1e-12);
}

TEST(FollowServoTest, ErrorsWithinTheDeadBandCommandNothingAndBeyondItStartFromZero) {
  // 16 px right: ex = 0.05, on the band's edge.
  EXPECT_EQ(after(box(336, 240, 120)).yaw_rate, 0.0);
  // 32 px right: ex = 0.1 -> 0.05 x 60 = 3 deg/s, not 6: no step at the edge.
  EXPECT_NEAR(after(box(352, 240, 120)).yaw_rate, 3.0, 1e-9);
}

TEST(FollowServoTest, EveryAxisStopsAtItsLimit) {
  // A tiny box at the top-left corner: every error near its largest.
  const FollowSetpoint sp = after(box(8, 8, 12));
  EXPECT_EQ(sp.yaw_rate, -30.0);
  EXPECT_EQ(sp.heave, -0.3);
  EXPECT_EQ(sp.surge, 0.4);
  FollowConfig c;
  c.max_yaw_rate = 10.0;
  c.max_surge = 0.1;
  c.max_heave = 0.05;
  const FollowSetpoint low = after(box(630, 470, 12), c);
  EXPECT_EQ(low.yaw_rate, 10.0);
  EXPECT_EQ(low.heave, 0.05);
  EXPECT_EQ(low.surge, 0.1);
}

TEST(FollowServoTest, ItCoastsOnTheLastSightingThenHoldsThenSaysTheDiverIsLost) {
  FollowServo servo;
  servo.start(0.0);
  servo.on_hand(box(480, 240, 120), 1.0);
  FollowServo::Output o = servo.update(1.4);  // within coast_s 0.5
  EXPECT_TRUE(o.in_sight);
  EXPECT_DOUBLE_EQ(o.setpoint.yaw_rate, 27.0);
  o = servo.update(1.6);  // past coast_s: hold station
  EXPECT_FALSE(o.in_sight);
  EXPECT_FALSE(o.lost);
  EXPECT_EQ(o.setpoint.yaw_rate, 0.0);
  EXPECT_NEAR(o.unseen_s, 0.6, 1e-12);
  EXPECT_FALSE(servo.update(3.9).lost);
  o = servo.update(4.1);  // 3.1 s without a hand: lost_after_s is 3
  EXPECT_TRUE(o.lost);
  EXPECT_EQ(o.setpoint.yaw_rate, 0.0);
  // Seen again before the caller ended FOLLOW: followed again.
  servo.on_hand(box(160, 240, 120), 4.2);
  o = servo.update(4.3);
  EXPECT_FALSE(o.lost);
  EXPECT_DOUBLE_EQ(o.setpoint.yaw_rate, -27.0);
}

TEST(FollowServoTest, TheTimeoutCountsFromTheStartUntilAHandIsSeen) {
  FollowServo servo;
  servo.start(100.0);
  EXPECT_FALSE(servo.update(102.9).lost);
  EXPECT_TRUE(servo.update(103.1).lost);
  EXPECT_EQ(servo.update(103.1).setpoint.surge, 0.0);
}

TEST(FollowServoTest, TheFramesCaptureTimeCountsNotWhenItArrived) {
  FollowServo servo;
  servo.start(0.0);
  servo.on_hand(box(480, 240, 120, 0.4), 1.0);  // captured at 0.6
  EXPECT_NEAR(servo.update(1.0).unseen_s, 0.4, 1e-12);
  EXPECT_FALSE(servo.update(1.2).in_sight) << "0.6 s after capture: past coast_s";
  // An older frame arriving late does not replace the newer one.
  servo.on_hand(box(160, 240, 120, 0.7), 1.05);  // captured at 0.35
  EXPECT_DOUBLE_EQ(servo.update(1.05).setpoint.yaw_rate, 27.0);
  // A frame from before FOLLOW began is not a sighting.
  FollowServo late;
  late.start(5.0);
  late.on_hand(box(480, 240, 120, 1.0), 5.5);
  EXPECT_FALSE(late.update(5.5).in_sight);
}

TEST(FollowServoTest, AnEmptyBoxOrImageIsNoSighting) {
  FollowServo servo;
  servo.start(0.0);
  servo.on_hand(HandSighting{0, 0, 0, 0, 640, 480, 0.0}, 0.1);
  servo.on_hand(HandSighting{10, 10, 40, 60, 0, 0, 0.0}, 0.1);
  EXPECT_FALSE(servo.update(0.1).in_sight);
}

TEST(FollowServoTest, ConfigurationErrorsNameTheField) {
  FollowConfig c;
  EXPECT_TRUE(check_follow_config(c).ok());
  c.lost_after_s = 0.0;
  EXPECT_EQ(check_follow_config(c).message(), "follow: lost_after_s must be > 0 s, got 0");
  c = FollowConfig{};
  c.target_height = 1.5;
  EXPECT_EQ(check_follow_config(c).message(), "follow: target_height must be in (0, 1), got 1.5");
  c = FollowConfig{};
  c.coast_s = 5.0;
  EXPECT_EQ(check_follow_config(c).message(), "follow: coast_s must be in [0, lost_after_s] s, got 5");
  c = FollowConfig{};
  c.yaw_gain = -1.0;
  EXPECT_EQ(check_follow_config(c).message(), "follow: yaw_gain must be >= 0 deg/s, got -1");
}

}  // namespace
}  // namespace afeis::vehicle
