// The simulated vehicle driven directly, command by command, in simulated
// time: durations from the configured rates, motion, limits, stop, battery.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "afeis/vehicle/sim.hpp"
#include "drive.hpp"

namespace afeis::vehicle {
namespace {

using testing::cmd;
using Kind = Progress::Kind;

struct Outcome {
  Progress progress;
  double seconds = 0.0;  // simulated, from start() to the step that ended it
};

// Starts `c` and steps by `dt` until it ends (or `limit_s` passes).
Outcome run(Adapter& a, const interpreter::Command& c, double dt = 0.05, double limit_s = 2000.0) {
  Status s = a.start(c);
  EXPECT_TRUE(s.ok()) << s.message();
  Outcome out;
  for (double t = 0.0; t < limit_s;) {
    out.progress = a.step(dt);
    t += dt;
    out.seconds = t;
    if (out.progress.kind != Kind::kRunning) break;
  }
  return out;
}

void step_for(Adapter& a, double seconds, double dt = 0.05) {
  for (double t = 0.0; t < seconds - 1e-9; t += dt) a.step(dt);
}

TEST(SimVehicleTest, StepBeforeAnyCommandReportsDone) {
  SimVehicle sim;
  EXPECT_EQ(sim.step(0.05).kind, Kind::kDone);
  EXPECT_EQ(sim.state().depth, 0.0);
}

TEST(SimVehicleTest, DownOneTakesItsDepthOverTheVerticalSpeed) {
  SimVehicle sim;
  Outcome o = run(sim, cmd("DOWN", 1.0));
  EXPECT_EQ(o.progress.kind, Kind::kDone);
  EXPECT_NEAR(o.seconds, 1.0 / 0.3, 0.051);  // 3.33 s, to within one step
  EXPECT_NEAR(sim.state().depth, 1.0, 1e-9);
  EXPECT_EQ(sim.state().x, 0.0);
  EXPECT_EQ(sim.state().heading, 0.0);
}

TEST(SimVehicleTest, DepthChangesContinuouslyAtTheVerticalSpeed) {
  SimVehicle sim;
  ASSERT_TRUE(sim.start(cmd("DOWN", 10.0)).ok());
  double last = 0.0;
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(sim.step(0.1).kind, Kind::kRunning);
    EXPECT_NEAR(sim.state().depth - last, 0.03, 1e-9) << "step " << i;
    last = sim.state().depth;
  }
}

TEST(SimVehicleTest, MovesRelativeToItsHeading) {
  SimVehicle sim;
  Outcome turn = run(sim, cmd("TURN_RIGHT", 90.0));
  EXPECT_NEAR(turn.seconds, 3.0, 0.051);
  EXPECT_EQ(sim.state().heading, 90.0);
  Outcome fwd = run(sim, cmd("FORWARD", 2.0));  // east
  EXPECT_NEAR(fwd.seconds, 4.0, 0.051);
  EXPECT_NEAR(sim.state().x, 0.0, 1e-9);
  EXPECT_NEAR(sim.state().y, 2.0, 1e-9);
  run(sim, cmd("LEFT", 1.0));  // north, still facing east
  EXPECT_NEAR(sim.state().x, 1.0, 1e-9);
  EXPECT_EQ(sim.state().heading, 90.0);
  run(sim, cmd("BACK", 0.5));  // west
  EXPECT_NEAR(sim.state().y, 1.5, 1e-9);
  run(sim, cmd("RIGHT", 3.0));  // south
  EXPECT_NEAR(sim.state().x, -2.0, 1e-9);
}

TEST(SimVehicleTest, HeadingWrapsIntoZeroTo360) {
  SimVehicle sim;
  run(sim, cmd("TURN_LEFT", 90.0));
  EXPECT_EQ(sim.state().heading, 270.0);
  Outcome full = run(sim, cmd("TURN_RIGHT", 360.0));
  EXPECT_NEAR(full.seconds, 12.0, 0.051);
  EXPECT_EQ(sim.state().heading, 270.0);
  run(sim, cmd("TURN_RIGHT", 100.0));
  EXPECT_NEAR(sim.state().heading, 10.0, 1e-9);
}

// The decision: the vehicle goes as far as it may, then the command fails,
// so the program does not go on as if the diver's depth had been reached.
TEST(SimVehicleTest, DescendingPastTheMaximumDepthStopsThereAndFails) {
  SimConfig c;
  c.max_depth = 5.0;
  SimVehicle sim(c);
  EXPECT_EQ(run(sim, cmd("DOWN", 4.0)).progress.kind, Kind::kDone);
  Outcome o = run(sim, cmd("DOWN", 3.0));
  EXPECT_EQ(o.progress.kind, Kind::kFailed);
  EXPECT_EQ(o.progress.reason, "reached the maximum depth 5 m, 2 m short");
  EXPECT_NEAR(o.seconds, 1.0 / 0.3, 0.051) << "it moved to the limit first";
  EXPECT_EQ(sim.state().depth, 5.0);
  step_for(sim, 5.0);
  EXPECT_EQ(sim.state().depth, 5.0);
}

TEST(SimVehicleTest, RisingPastTheSurfaceStopsThereAndFails) {
  SimVehicle sim;
  run(sim, cmd("DOWN", 1.0));
  Outcome o = run(sim, cmd("UP", 2.5));
  EXPECT_EQ(o.progress.kind, Kind::kFailed);
  EXPECT_EQ(o.progress.reason, "reached the surface, 1.5 m short");
  EXPECT_EQ(sim.state().depth, 0.0);
}

TEST(SimVehicleTest, SurfaceRisesToZero) {
  SimVehicle sim;
  run(sim, cmd("DOWN", 3.0));
  Outcome o = run(sim, cmd("SURFACE"));
  EXPECT_EQ(o.progress.kind, Kind::kDone);
  EXPECT_NEAR(o.seconds, 10.0, 0.051);
  EXPECT_EQ(sim.state().depth, 0.0);
}

TEST(SimVehicleTest, HoverHoldsPositionForItsTime) {
  SimVehicle sim;
  run(sim, cmd("FORWARD", 1.0));
  Outcome o = run(sim, cmd("HOVER", 5.0));
  EXPECT_EQ(o.progress.kind, Kind::kDone);
  EXPECT_NEAR(o.seconds, 5.0, 0.051);
  EXPECT_NEAR(sim.state().x, 1.0, 1e-9);
  EXPECT_EQ(sim.state().depth, 0.0);
}

TEST(SimVehicleTest, SnapshotTakesOnePhotoInHalfASecond) {
  SimVehicle sim;
  Outcome o = run(sim, cmd("SNAPSHOT"));
  EXPECT_NEAR(o.seconds, 0.5, 0.051);
  EXPECT_EQ(sim.state().snapshots, 1);
  step_for(sim, 10.0);
  EXPECT_EQ(sim.state().snapshots, 1);
}

TEST(SimVehicleTest, SnapshotWithAnIntervalKeepsTakingPhotosWhileOtherCommandsRun) {
  SimVehicle sim;
  Outcome o = run(sim, cmd("SNAPSHOT", 2.0));
  EXPECT_NEAR(o.seconds, 0.5, 0.051);
  EXPECT_EQ(sim.state().snapshots, 1);
  run(sim, cmd("FORWARD", 5.5));  // 11 s: five more
  EXPECT_EQ(sim.state().snapshots, 6);
  EXPECT_NEAR(sim.state().x, 5.5, 1e-9) << "photos do not hold up the motion";
  run(sim, cmd("SNAPSHOT", 0.0));  // stops them
  step_for(sim, 10.0);
  EXPECT_EQ(sim.state().snapshots, 6);
}

TEST(SimVehicleTest, IntervalPhotosEndWithTheProgram) {
  SimVehicle sim;
  sim.begin_program();
  run(sim, cmd("SNAPSHOT", 1.0));
  step_for(sim, 3.2);
  EXPECT_EQ(sim.state().snapshots, 4);
  sim.end_program();
  step_for(sim, 10.0);
  EXPECT_EQ(sim.state().snapshots, 4);
}

TEST(SimVehicleTest, CircleGoesRoundToTheRightAndEndsWhereItStarted) {
  SimVehicle sim;
  run(sim, cmd("TURN_RIGHT", 45.0));
  run(sim, cmd("FORWARD", 1.0));
  const VehicleState start = sim.state();
  ASSERT_TRUE(sim.start(cmd("CIRCLE", 2.0)).ok());
  double farthest = 0.0, seconds = 0.0;
  double heading_change = 0.0, last_heading = start.heading;
  while (sim.step(0.05).kind == Kind::kRunning) {
    seconds += 0.05;
    const VehicleState s = sim.state();
    farthest = std::max(farthest, std::hypot(s.x - start.x, s.y - start.y));
    double d = s.heading - last_heading;
    if (d < -180.0) d += 360.0;
    heading_change += d;
    last_heading = s.heading;
    ASSERT_LT(seconds, 100.0);
  }
  seconds += 0.05;
  EXPECT_NEAR(seconds, 2.0 * M_PI * 2.0 / 0.5, 0.06);  // 25.1 s at 0.5 m/s
  EXPECT_NEAR(farthest, 4.0, 0.01) << "the far side is a diameter away";
  EXPECT_GT(heading_change, 350.0) << "clockwise, all the way round";
  EXPECT_NEAR(sim.state().x, start.x, 1e-9);
  EXPECT_NEAR(sim.state().y, start.y, 1e-9);
  EXPECT_EQ(sim.state().heading, start.heading);
}

TEST(SimVehicleTest, ATightCircleIsLimitedByTheYawRate) {
  SimVehicle sim;
  Outcome o = run(sim, cmd("CIRCLE", 0.1));
  EXPECT_NEAR(o.seconds, 12.0, 0.051);  // 360 deg at 30 deg/s
  Outcome d = run(sim, cmd("CIRCLE"));     // r = 1: 2 pi m at 0.5 m/s
  EXPECT_NEAR(d.seconds, 2.0 * M_PI / 0.5, 0.051);
}

TEST(SimVehicleTest, GotoTurnsThenGoesStraightToTheLocation) {
  SimVehicle sim;
  Outcome one = run(sim, cmd("GOTO", "LOC1"));  // (10, 0, 2): ahead, no turn
  EXPECT_EQ(one.progress.kind, Kind::kDone);
  EXPECT_NEAR(one.seconds, 20.0, 0.051);
  EXPECT_EQ(sim.state().x, 10.0);
  EXPECT_EQ(sim.state().y, 0.0);
  EXPECT_EQ(sim.state().depth, 2.0);
  Outcome two = run(sim, cmd("GOTO", "LOC2"));  // (0, 10, 5): turn 135 deg, then 14.1 m
  EXPECT_NEAR(two.seconds, 135.0 / 30.0 + std::sqrt(200.0) / 0.5, 0.06);
  EXPECT_EQ(sim.state().x, 0.0);
  EXPECT_EQ(sim.state().y, 10.0);
  EXPECT_EQ(sim.state().depth, 5.0);
  EXPECT_NEAR(sim.state().heading, 135.0, 1e-6);
}

TEST(SimVehicleTest, GotoUsesTheConfiguredLocations) {
  SimConfig c;
  c.locations = {{"WRECK", {0.0, -3.0, 1.5}}};
  SimVehicle sim(c);
  ASSERT_TRUE(sim.start(cmd("GOTO", "LOC1")).message().find("not one of WRECK") != std::string::npos);
  run(sim, cmd("GOTO", "WRECK"));
  EXPECT_NEAR(sim.state().y, -3.0, 1e-9);
  EXPECT_EQ(sim.state().depth, 1.5);
}

TEST(SimVehicleTest, ReturnGoesBackToWhereTheProgramBegan) {
  SimVehicle sim;
  run(sim, cmd("FORWARD", 3.0));
  sim.begin_program();
  run(sim, cmd("RIGHT", 2.0));
  run(sim, cmd("DOWN", 1.0));
  Outcome o = run(sim, cmd("RETURN"));
  EXPECT_EQ(o.progress.kind, Kind::kDone);
  EXPECT_NEAR(sim.state().x, 3.0, 1e-9);
  EXPECT_NEAR(sim.state().y, 0.0, 1e-9);
  EXPECT_EQ(sim.state().depth, 0.0);
}

TEST(SimVehicleTest, ReturnBeforeAnyProgramGoesToTheStart) {
  SimVehicle sim;
  run(sim, cmd("FORWARD", 3.0));
  run(sim, cmd("RETURN"));
  EXPECT_NEAR(sim.state().x, 0.0, 1e-9);
}

// The diver's glove as a 640 x 480 camera sees it: centre (cx, cy), height h [px].
HandSighting hand(int cx, int cy, int h) { return HandSighting{cx - h / 3, cy - h / 2, 2 * h / 3, h, 640, 480, 0.0}; }

TEST(SimVehicleTest, FollowWithoutATimeRunsUntilStoppedWhileTheDiverStaysInView) {
  SimVehicle sim;
  ASSERT_TRUE(sim.start(cmd("FOLLOW")).ok());
  for (int i = 0; i < 2000; ++i) {
    sim.on_hand(hand(320, 240, 120));  // centred, at the target size: nothing to correct
    Progress p = sim.step(0.5);
    ASSERT_EQ(p.kind, Kind::kRunning);
    ASSERT_TRUE(p.until_stopped);
  }
  EXPECT_EQ(sim.state().x, 0.0);
  EXPECT_EQ(sim.state().heading, 0.0);
  sim.stop();
  Progress p = sim.step(0.05);
  EXPECT_EQ(p.kind, Kind::kFailed);
  EXPECT_EQ(p.reason, "stopped");
  ASSERT_TRUE(sim.start(cmd("FOLLOW", 5.0)).ok());
  Outcome timed;
  for (double t = 0.0; t < 10.0; t += 0.05) {
    sim.on_hand(hand(320, 240, 120));
    timed.progress = sim.step(0.05);
    timed.seconds = t + 0.05;
    if (timed.progress.kind != Kind::kRunning) break;
  }
  EXPECT_EQ(timed.progress.kind, Kind::kDone);
  EXPECT_NEAR(timed.seconds, 5.0, 0.051);
}

TEST(SimVehicleTest, FollowTurnsTowardsTheHandAndClosesOnASmallOne) {
  SimVehicle sim;
  ASSERT_TRUE(sim.start(cmd("FOLLOW", 2.0)).ok());
  for (int i = 0; i < 20; ++i) {  // 1 s: a small hand on the right, high
    sim.on_hand(hand(480, 120, 60));
    sim.step(0.05);
  }
  // ex = 0.5, ey = -0.5, es = 0.5 (60 px of the 120 wanted): after the dead
  // band of 0.05, 27 deg/s right, 0.18 m/s up (at the surface: stays 0), 0.36 m/s ahead.
  EXPECT_NEAR(sim.state().heading, 27.0, 0.01);
  EXPECT_EQ(sim.state().depth, 0.0);
  EXPECT_NEAR(std::hypot(sim.state().x, sim.state().y), 0.36, 0.01);
  EXPECT_GT(sim.state().y, 0.0) << "went ahead along a heading turned right, towards the east";
}

TEST(SimVehicleTest, FollowWithoutAHandHoldsThenFailsAsTheDiverLost) {
  SimVehicle sim;
  ASSERT_TRUE(sim.start(cmd("FOLLOW")).ok());
  Outcome o;
  for (double t = 0.0; t < 10.0; t += 0.05) {
    o.progress = sim.step(0.05);
    o.seconds = t + 0.05;
    if (o.progress.kind != Kind::kRunning) break;
  }
  EXPECT_EQ(o.progress.kind, Kind::kFailed);
  EXPECT_EQ(o.progress.reason, "lost the diver: no hand seen for 3 s");
  EXPECT_NEAR(o.seconds, 3.05, 0.051);
  EXPECT_EQ(sim.state().x, 0.0);
  EXPECT_EQ(sim.state().heading, 0.0);
}

TEST(SimVehicleTest, StopHaltsAtOnceAndReportsStoppedUntilTheNextStart) {
  SimVehicle sim;
  ASSERT_TRUE(sim.start(cmd("DOWN", 10.0)).ok());
  step_for(sim, 2.0);
  sim.stop();
  const double depth = sim.state().depth;
  EXPECT_NEAR(depth, 0.6, 0.02);
  for (int i = 0; i < 100; ++i) {
    Progress p = sim.step(0.05);
    ASSERT_EQ(p.kind, Kind::kFailed);
    ASSERT_EQ(p.reason, "stopped");
  }
  EXPECT_EQ(sim.state().depth, depth);
  EXPECT_EQ(run(sim, cmd("UP", 0.6)).progress.kind, Kind::kDone);
  EXPECT_NEAR(sim.state().depth, 0.0, 1e-9);
}

TEST(SimVehicleTest, StopWhenIdleLeavesTheLastOutcome) {
  SimVehicle sim;
  run(sim, cmd("UP", 0.0));
  sim.stop();
  EXPECT_EQ(sim.step(0.05).kind, Kind::kDone);
}

TEST(SimVehicleTest, StartRefusesWhatTheCapabilitiesRefuse) {
  SimVehicle sim;
  EXPECT_EQ(sim.start(cmd("DOWN", 120.0)).message(), "argument 1 is 120 m, above the maximum 100 m");
  EXPECT_EQ(sim.start(cmd("JUMP")).message(), "the vehicle has no command JUMP");
  EXPECT_EQ(sim.step(0.05).kind, Kind::kDone) << "nothing started";
}

TEST(SimVehicleTest, AnEmptyBatteryFailsTheCommandAndRefusesTheNext) {
  SimConfig c;
  c.battery_drain = 0.01;  // 100 s
  SimVehicle sim(c);
  step_for(sim, 10.0);
  EXPECT_NEAR(sim.state().battery, 0.9, 1e-6);
  Outcome o = run(sim, cmd("DOWN", 100.0));
  EXPECT_EQ(o.progress.kind, Kind::kFailed);
  EXPECT_EQ(o.progress.reason, "battery empty");
  EXPECT_NEAR(o.seconds, 90.0, 0.051);
  EXPECT_EQ(sim.state().battery, 0.0);
  EXPECT_EQ(sim.state().faults, std::vector<std::string>{"battery empty"});
  EXPECT_EQ(sim.start(cmd("SURFACE")).message(), "battery empty");
}

TEST(SimVehicleTest, TimeScaleRunsSimulatedTimeFaster) {
  SimConfig c;
  c.time_scale = 2.0;
  SimVehicle sim(c);
  Outcome o = run(sim, cmd("DOWN", 1.0));
  EXPECT_NEAR(o.seconds, 1.0 / 0.6, 0.051);  // real seconds
  EXPECT_NEAR(sim.sim_time(), 2.0 * o.seconds, 1e-9);
}

TEST(SimVehicleTest, BadTimeStepsCountAsZero) {
  SimVehicle sim;
  ASSERT_TRUE(sim.start(cmd("DOWN", 1.0)).ok());
  sim.step(-1.0);
  sim.step(std::numeric_limits<double>::quiet_NaN());
  sim.step(std::numeric_limits<double>::infinity());
  EXPECT_EQ(sim.state().depth, 0.0);
  EXPECT_EQ(sim.sim_time(), 0.0);
}

TEST(SimVehicleTest, RecordsFeedback) {
  SimVehicle sim;
  Adapter& a = sim;
  a.feedback(Feedback::kSignalAccepted);
  a.feedback(Feedback::kProgramRejected);
  EXPECT_EQ(sim.feedback_log(), (std::vector<Feedback>{Feedback::kSignalAccepted, Feedback::kProgramRejected}));
}

TEST(SimVehicleTest, CapabilitiesListTheCommandSetWithUnitsAndRanges) {
  Capabilities caps = SimVehicle().capabilities();
  EXPECT_EQ(caps.kind, "sim");
  std::vector<std::string> names;
  for (const CommandSpec& c : caps.commands) {
    names.push_back(c.name);
    EXPECT_EQ(c.args.size(), static_cast<std::size_t>(c.max_args)) << c.name;
    EXPECT_FALSE(c.description.empty()) << c.name;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"FORWARD", "BACK", "LEFT", "RIGHT", "UP", "DOWN", "TURN_LEFT",
                                             "TURN_RIGHT", "SURFACE", "HOVER", "SNAPSHOT", "CIRCLE", "GOTO",
                                             "FOLLOW", "RETURN"}));
  const CommandSpec& turn = caps.commands[6];
  EXPECT_EQ(turn.args[0].unit, "deg");
  EXPECT_EQ(turn.args[0].max, 360.0);
  EXPECT_EQ(caps.commands[12].args[0].names, (std::vector<std::string>{"LOC1", "LOC2"}));
}

TEST(SimVehicleTest, AnInvalidConfigIsNamedAndReplacedByDefaults) {
  SimConfig c;
  c.speed = 0.0;
  c.vertical_speed = 0.6;
  EXPECT_EQ(check_sim_config(c).message(), "sim: speed must be > 0 m/s, got 0");
  EXPECT_TRUE(check_sim_config(SimConfig{}).ok());
  SimConfig deep;
  deep.locations["LOC1"].depth = 200.0;
  EXPECT_EQ(check_sim_config(deep).message(), "sim: location LOC1 must have finite x, y and a depth in [0, 100 m]");
  SimVehicle sim(c);
  EXPECT_EQ(sim.config().speed, 0.5);
  EXPECT_EQ(sim.config().vertical_speed, 0.6);
}

TEST(SimVehicleTest, MakeSimGivesTheSimBehindTheInterface) {
  std::unique_ptr<Adapter> a = make_sim(SimConfig{});
  EXPECT_EQ(a->capabilities().kind, "sim");
  Outcome o = run(*a, cmd("DOWN", 0.3));
  EXPECT_NEAR(o.seconds, 1.0, 0.051);
  EXPECT_NEAR(a->state().depth, 0.3, 1e-9);
}

}  // namespace
}  // namespace afeis::vehicle
