// The MAVLink adapter against the fake ArduSub (tests/peers/mavlink,
// node-mavlink: an implementation no one here wrote), over real TCP on the
// loopback, in real time: the adapter is stepped every 50 ms as the vehicle
// service does, and the fake's own state says what the vehicle really did.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <thread>

#include "afeis/interpreter/program.hpp"
#include "afeis/mavlink/messages.hpp"
#include "afeis/vehicle/mavlink.hpp"
#include "eventually.hpp"
#include "fake_ardusub.hpp"
#include "temp_dir.hpp"

namespace afeis::vehicle {
namespace {

using namespace std::chrono_literals;
using afeis::testing::FakeArduSub;
namespace ip = afeis::interpreter;

const char* kKey = "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff";

ip::Command cmd(const std::string& name, std::vector<double> args = {}) {
  ip::Command c;
  c.name = name;
  for (double a : args) c.args.push_back(ip::Value::of(a));
  return c;
}

MavlinkConfig config_for(const FakeArduSub& fake) {
  MavlinkConfig c;
  auto link = mavlink::parse_link_spec("tcp:127.0.0.1:" + std::to_string(fake.port()), "test");
  EXPECT_TRUE(link.ok());
  if (link.ok()) c.link = *link;
  c.locations = {{"LOC1", {3.0, 0.0, 1.0}}};
  return c;
}

// An adapter and the loop that steps it every 50 ms.
class Driven {
 public:
  explicit Driven(MavlinkConfig c) {
    auto a = make_mavlink(std::move(c));
    EXPECT_TRUE(a.ok()) << (a.ok() ? "" : a.error().message);
    if (a.ok()) adapter = std::move(*a);
  }
  ~Driven() {
    if (::testing::Test::HasFailure()) {
      std::cerr << "---- adapter log ----\n" << log << "----\n";
    }
  }
  // Steps until `done` holds (true) or `timeout` passes (false).
  bool until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      step();
      if (done()) return true;
      std::this_thread::sleep_for(50ms);
    }
    return done();
  }
  void run_for(std::chrono::milliseconds t) { until([] { return false; }, t); }
  Progress step() {
    last = adapter->step(0.05);
    for (const auto& l : adapter->take_log()) log += l.text + "\n";
    return last;
  }
  bool connected() { return until([&] { return adapter->state().faults.empty(); }, 10s); }
  // Runs `c` to its end; the final progress.
  Progress run(const ip::Command& c, std::chrono::milliseconds timeout = 40s) {
    auto st = adapter->start(c);
    EXPECT_TRUE(st.ok()) << st.message();
    if (!st.ok()) return Progress{Progress::Kind::kFailed, st.message(), false};
    until([&] { return last.kind != Progress::Kind::kRunning; }, timeout);
    return last;
  }
  bool has(const std::string& command) const {
    for (const auto& c : adapter->capabilities().commands) {
      if (c.name == command) return true;
    }
    return false;
  }

  std::unique_ptr<Adapter> adapter;
  Progress last;
  std::string log;
};

TEST(MavlinkVehicleTest, ItWaitsForTheSubmarinesHeartbeatAndReadsItsModeAndArmedState) {
  FakeArduSub fake;
  Driven v(config_for(fake));
  ASSERT_TRUE(v.adapter);
  EXPECT_FALSE(v.adapter->state().faults.empty());  // waiting for the heartbeat
  ASSERT_TRUE(v.connected()) << v.adapter->state().faults.front();
  EXPECT_NE(v.log.find("MANUAL, disarmed"), std::string::npos) << v.log;
  EXPECT_EQ(v.adapter->capabilities().kind, "mavlink");
  EXPECT_FALSE(v.has("GOTO"));  // no position estimate
  EXPECT_TRUE(v.has("FOLLOW"));  // the camera's recognizer sees the diver, not the autopilot
  EXPECT_EQ(fake.state("armed"), 0);  // connecting arms nothing
}

TEST(MavlinkVehicleTest, DownArmsEntersDepthHoldAndEndsAtTheDepthThePressureSays) {
  FakeArduSub fake;
  Driven v(config_for(fake));
  ASSERT_TRUE(v.connected());
  const Progress p = v.run(cmd("DOWN", {1.5}));
  EXPECT_EQ(p.kind, Progress::Kind::kDone) << p.reason;
  EXPECT_NEAR(fake.state("depth"), 1.5, 0.15) << fake.state();
  EXPECT_NEAR(v.adapter->state().depth, 1.5, 0.15);
  EXPECT_EQ(fake.state("armed"), 1);
  EXPECT_EQ(fake.state("mode"), 2);  // ALT_HOLD
  EXPECT_FALSE(fake.events_with("\"event\":\"arm\"").empty());
  // A second DOWN adds to the target, not to where the first one stopped.
  EXPECT_EQ(v.run(cmd("DOWN", {1.0})).kind, Progress::Kind::kDone);
  EXPECT_NEAR(fake.state("depth"), 2.5, 0.15);
  EXPECT_EQ(v.run(cmd("SURFACE")).kind, Progress::Kind::kDone);
  EXPECT_NEAR(fake.state("depth"), 0.0, 0.15);
}

TEST(MavlinkVehicleTest, ItKeepsTheAutopilotArmedWithHeartbeatsAndPilotInputWhileIdle) {
  FakeArduSub fake;
  Driven v(config_for(fake));
  ASSERT_TRUE(v.connected());
  ASSERT_EQ(v.run(cmd("DOWN", {0.5})).kind, Progress::Kind::kDone);
  v.run_for(7s);  // longer than both failsafes (5 s GCS, 3 s pilot input)
  EXPECT_EQ(fake.state("armed"), 1) << fake.state();
  EXPECT_TRUE(fake.events_with("failsafe").empty());
}

TEST(MavlinkVehicleTest, TurnsEndAtTheHeadingTheAttitudeSays) {
  for (auto how : {MavlinkConfig::TurnWith::kAttitudeTarget, MavlinkConfig::TurnWith::kStick}) {
    FakeArduSub fake;
    MavlinkConfig c = config_for(fake);
    c.turn_with = how;
    Driven v(c);
    ASSERT_TRUE(v.connected());
    const Progress p = v.run(cmd("TURN_RIGHT", {90}));
    EXPECT_EQ(p.kind, Progress::Kind::kDone) << p.reason;
    EXPECT_NEAR(fake.state("heading"), 90.0, 4.0) << fake.state();
    EXPECT_EQ(v.run(cmd("TURN_LEFT", {45})).kind, Progress::Kind::kDone);
    EXPECT_NEAR(fake.state("heading"), 45.0, 4.0) << fake.state();
  }
}

TEST(MavlinkVehicleTest, WithoutAPositionEstimateMovesAreTimedThrustAndSaySo) {
  FakeArduSub fake;
  Driven v(config_for(fake));
  ASSERT_TRUE(v.connected());
  const auto caps = v.adapter->capabilities();
  EXPECT_NE(caps.commands.front().description.find("dead reckoning"), std::string::npos);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(v.run(cmd("FORWARD", {1.0})).kind, Progress::Kind::kDone);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NEAR(took, 1.0 / 0.25, 1.5);  // calibrated_speed 0.25 m/s, plus arming
  EXPECT_GT(fake.state("x"), 0.3) << fake.state();
  EXPECT_NEAR(v.adapter->state().x, 1.0, 0.05);  // dead-reckoned
}

TEST(MavlinkVehicleTest, APositionEstimateBringsGotoAndPositionTargetsAndItsLossTakesThemAway) {
  FakeArduSub fake({"--position"});
  Driven v(config_for(fake));
  ASSERT_TRUE(v.connected());
  ASSERT_TRUE(v.until([&] { return v.has("GOTO"); }, 5s)) << v.log;
  EXPECT_TRUE(v.has("RETURN"));
  EXPECT_TRUE(v.has("CIRCLE"));
  EXPECT_NE(v.adapter->capabilities().commands.front().description.find("position target"), std::string::npos);
  v.adapter->begin_program();
  Progress p = v.run(cmd("FORWARD", {2.0}));
  EXPECT_EQ(p.kind, Progress::Kind::kDone) << p.reason;
  EXPECT_NEAR(fake.state("x"), 2.0, 0.35) << fake.state();
  EXPECT_EQ(fake.state("mode"), 4);  // GUIDED
  ip::Command go = cmd("GOTO");
  go.args.push_back(ip::Value::of(std::string("LOC1")));
  p = v.run(go);
  EXPECT_EQ(p.kind, Progress::Kind::kDone) << p.reason;
  EXPECT_NEAR(fake.state("x"), 3.0, 0.35);
  EXPECT_NEAR(fake.state("depth"), 1.0, 0.15);
  p = v.run(cmd("RETURN"));
  EXPECT_EQ(p.kind, Progress::Kind::kDone) << p.reason;
  EXPECT_NEAR(fake.state("x"), 0.0, 0.35);
  EXPECT_NEAR(fake.state("y"), 0.0, 0.35);
}

TEST(MavlinkVehicleTest, ARefusedArmFailsTheCommandWithTheAutopilotsReason) {
  FakeArduSub fake({"--refuse-arm", "Check depth sensor"});
  Driven v(config_for(fake));
  ASSERT_TRUE(v.connected());
  const Progress p = v.run(cmd("DOWN", {1.0}), 15s);
  ASSERT_EQ(p.kind, Progress::Kind::kFailed);
  EXPECT_NE(p.reason.find("arming refused by the autopilot (FAILED)"), std::string::npos) << p.reason;
  EXPECT_NE(p.reason.find("PreArm: Check depth sensor"), std::string::npos) << p.reason;
  EXPECT_NE(v.log.find("autopilot: PreArm: Check depth sensor"), std::string::npos) << v.log;
  EXPECT_EQ(fake.state("armed"), 0);
}

TEST(MavlinkVehicleTest, TheAutopilotsHeartbeatCutIsAFaultThatFailsTheCommandAndClearsWhenItReturns) {
  FakeArduSub fake({"--mute-s", "5"});
  Driven v(config_for(fake));
  ASSERT_TRUE(v.connected());
  ASSERT_TRUE(v.adapter->start(cmd("DOWN", {20})).ok());
  ASSERT_TRUE(v.until([&] { return fake.state("depth") > 0.3; }, 10s));
  fake.signal(SIGUSR1);
  const auto cut = std::chrono::steady_clock::now();
  ASSERT_TRUE(v.until([&] { return v.last.kind == Progress::Kind::kFailed; }, 6s)) << v.log;
  const double after = std::chrono::duration<double>(std::chrono::steady_clock::now() - cut).count();
  // The timeout (3 s) runs from the last heartbeat, which came up to 1 s (its
  // period) before the cut.
  EXPECT_GE(after, 1.9);
  EXPECT_LE(after, 4.5);
  EXPECT_NE(v.last.reason.find("autopilot heartbeat lost"), std::string::npos) << v.last.reason;
  const auto faults = v.adapter->state().faults;
  ASSERT_FALSE(faults.empty());
  EXPECT_NE(faults.front().find("autopilot heartbeat lost"), std::string::npos);
  EXPECT_FALSE(v.adapter->start(cmd("HOVER", {1})).ok());
  // Back: the fault clears and commands run again.
  ASSERT_TRUE(v.until([&] { return v.adapter->state().faults.empty(); }, 8s)) << v.log;
  EXPECT_NE(v.log.find("heartbeat back"), std::string::npos) << v.log;
  EXPECT_EQ(v.run(cmd("HOVER", {1})).kind, Progress::Kind::kDone);
}

TEST(MavlinkVehicleTest, AbortHoldsTheDepthAtOnce) {
  FakeArduSub fake;
  Driven v(config_for(fake));
  ASSERT_TRUE(v.connected());
  ASSERT_TRUE(v.adapter->start(cmd("DOWN", {10})).ok());
  ASSERT_TRUE(v.until([&] { return fake.state("depth") > 1.5 && fake.state("vz") > 0.3; }, 15s)) << fake.state();
  const double at_stop = fake.state("depth");
  v.adapter->stop();
  EXPECT_EQ(v.step().kind, Progress::Kind::kFailed);
  EXPECT_EQ(v.last.reason, "stopped");
  // Within half a second it no longer descends (vz is down positive) ...
  v.run_for(500ms);
  EXPECT_LE(fake.state("vz"), 0.02) << fake.state();
  // ... and it holds the depth where it was stopped: never much past it, back at it.
  double deepest = 0;
  v.until([&] {
    deepest = std::max(deepest, fake.state("depth"));
    return false;
  }, 3s);
  EXPECT_LT(deepest, at_stop + 0.25) << fake.state();
  EXPECT_NEAR(fake.state("depth"), at_stop, 0.1) << fake.state();
  EXPECT_EQ(fake.state("mode"), 2);
  EXPECT_EQ(fake.state("armed"), 1);
}

TEST(MavlinkVehicleTest, AbortByConfigurationDisarms) {
  FakeArduSub fake;
  MavlinkConfig c = config_for(fake);
  c.abort_action = MavlinkConfig::Action::kDisarm;
  Driven v(c);
  ASSERT_TRUE(v.connected());
  ASSERT_TRUE(v.adapter->start(cmd("DOWN", {10})).ok());
  ASSERT_TRUE(v.until([&] { return fake.state("armed") == 1; }, 10s));
  v.adapter->stop();
  EXPECT_TRUE(v.until([&] { return fake.state("armed") == 0; }, 2s)) << fake.state();
}

TEST(MavlinkVehicleTest, FeedbackFlashesTheLightsOnTheirServoChannel) {
  FakeArduSub fake;
  MavlinkConfig c = config_for(fake);
  c.lights.channel = 9;
  Driven v(c);
  ASSERT_TRUE(v.connected());
  v.adapter->feedback(Feedback::kSignalRejected);  // two flashes
  ASSERT_TRUE(v.until([&] { return fake.events_with("\"servo\"").size() >= 4; }, 5s));
  const auto servo = fake.events_with("\"servo\"");
  ASSERT_EQ(servo.size(), 4u);
  for (std::size_t i = 0; i < servo.size(); ++i) {
    EXPECT_EQ(afeis::testing::json_number(servo[i], "channel"), 9) << servo[i];
    EXPECT_EQ(afeis::testing::json_number(servo[i], "pwm"), i % 2 == 0 ? 1900 : 1100) << servo[i];
  }
}

TEST(MavlinkVehicleTest, SnapshotsCountPhotosAndAnIntervalKeepsTakingThem) {
  FakeArduSub fake;
  Driven v(config_for(fake));
  ASSERT_TRUE(v.connected());
  EXPECT_EQ(v.run(cmd("SNAPSHOT")).kind, Progress::Kind::kDone);
  EXPECT_EQ(v.adapter->state().snapshots, 1);
  EXPECT_EQ(v.run(cmd("SNAPSHOT", {1})).kind, Progress::Kind::kDone);
  v.run_for(2200ms);
  EXPECT_GE(v.adapter->state().snapshots, 3);
  v.adapter->end_program();
  const int n = v.adapter->state().snapshots;
  v.run_for(1500ms);
  EXPECT_EQ(v.adapter->state().snapshots, n);
}

TEST(MavlinkVehicleTest, WithSigningBothEndsTalkAndAWrongKeyHearsNothing) {
  FakeArduSub fake({"--signing-key", kKey});
  MavlinkConfig good = config_for(fake);
  good.signing_key = *mavlink::parse_signing_key(kKey, "test");
  {
    Driven v(good);
    ASSERT_TRUE(v.connected()) << v.log;
    EXPECT_EQ(v.run(cmd("DOWN", {0.5})).kind, Progress::Kind::kDone);  // the fake obeyed signed commands
    EXPECT_NEAR(fake.state("depth"), 0.5, 0.15);
  }
  MavlinkConfig wrong = good;
  wrong.signing_key->bytes[0] ^= 1;
  Driven v(wrong);
  v.run_for(3s);
  ASSERT_FALSE(v.adapter->state().faults.empty());
  EXPECT_NE(v.adapter->state().faults.front().find("waiting for the autopilot's heartbeat"), std::string::npos);
  // After 10 s it says so once, with the counts that point at the key.
  v.until([&] { return v.log.find("no heartbeat from the autopilot after 10 s") != std::string::npos; }, 9s);
  EXPECT_NE(v.log.find("no heartbeat from the autopilot after 10 s"), std::string::npos) << v.log;
  EXPECT_EQ(v.log.find(" 0 unsigned or badly signed"), std::string::npos) << v.log;
}

TEST(MavlinkVehicleTest, ADownPastTheMaximumDepthStopsThereAndFails) {
  FakeArduSub fake;
  MavlinkConfig c = config_for(fake);
  c.max_depth = 1.0;
  Driven v(c);
  ASSERT_TRUE(v.connected());
  const Progress p = v.run(cmd("DOWN", {1.0}));
  ASSERT_EQ(p.kind, Progress::Kind::kDone);
  const Progress q = v.run(cmd("DOWN", {0.5}));
  ASSERT_EQ(q.kind, Progress::Kind::kFailed);
  EXPECT_EQ(q.reason, "reached the maximum depth 1 m, 0.50 m short");
  EXPECT_NEAR(fake.state("depth"), 1.0, 0.15);
}

TEST(MavlinkVehicleTest, AMissingAutopilotRefusesCommandsAndSaysWhereItListens) {
  const afeis::testing::TempDir dir("mavlink");
  MavlinkConfig c;
  c.link = *mavlink::parse_link_spec("udp-listen:127.0.0.1:0", "test");
  auto a = make_mavlink(c);
  ASSERT_TRUE(a.ok());
  (*a)->step(0.05);
  const auto st = (*a)->start(cmd("DOWN", {1}));
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("no heartbeat from the autopilot yet on udp-listen:127.0.0.1:0"), std::string::npos)
      << st.message();
}

// The signed angle a - b in (-180, 180] [deg].
double turned(double a, double b) { return std::remainder(a - b, 360.0); }

// FOLLOW flies by stick in depth hold, from the hand boxes given to on_hand()
// (the vehicle service's gesture/frames): a small centred box drives it
// ahead, a box left of centre turns it left, and without a hand for
// lost_after_s it stops (neutral sticks; ArduSub holds depth and heading) and
// FOLLOW fails as "lost the diver".
TEST(MavlinkVehicleTest, FollowDrivesTheSticksFromTheHandBoxAndStopsWhenTheDiverIsLost) {
  FakeArduSub fake;
  MavlinkConfig c = config_for(fake);
  c.follow.lost_after_s = 1.5;
  Driven v(c);
  ASSERT_TRUE(v.connected());
  ASSERT_TRUE(v.adapter->start(cmd("FOLLOW")).ok());
  auto box = [](int cx, int h) { return HandSighting{cx - h / 3, 240 - h / 2, 2 * h / 3, h, 640, 480, 0.05}; };
  // Armed and in ALT_HOLD first: the servo starts then.
  ASSERT_TRUE(v.until([&] { return fake.state("armed") == 1 && fake.state("mode") == 2; }, 10s)) << fake.state();
  const double x0 = fake.state("x"), y0 = fake.state("y"), h0 = fake.state("heading");
  v.until([&] {
    v.adapter->on_hand(box(320, 60));  // centred, half the target height: ahead
    return false;
  }, 2s);
  EXPECT_EQ(v.last.kind, Progress::Kind::kRunning) << v.last.reason;
  EXPECT_TRUE(v.last.until_stopped);
  EXPECT_GT(std::hypot(fake.state("x") - x0, fake.state("y") - y0), 0.3) << fake.state();  // 1 m when measured
  EXPECT_LT(std::abs(turned(fake.state("heading"), h0)), 5.0) << fake.state();
  const double h1 = fake.state("heading");
  v.until([&] {
    v.adapter->on_hand(box(120, 120));  // left of centre, at the target height: turn left
    return false;
  }, 2s);
  EXPECT_LT(turned(fake.state("heading"), h1), -20.0) << fake.state();  // -61 deg when measured
  // No more hands: lost after 1.5 s, then the vehicle holds its heading.
  EXPECT_TRUE(v.until([&] { return v.last.kind != Progress::Kind::kRunning; }, 4s));
  EXPECT_EQ(v.last.kind, Progress::Kind::kFailed);
  EXPECT_EQ(v.last.reason, "lost the diver: no hand seen for 1.5 s");
  v.run_for(1s);  // the turn's rate dies away
  const double h2 = fake.state("heading");
  v.run_for(1500ms);
  EXPECT_LT(std::abs(turned(fake.state("heading"), h2)), 3.0) << fake.state();
  EXPECT_EQ(fake.state("armed"), 1);
  EXPECT_EQ(fake.state("mode"), 2);
}

// A minimal autopilot of our own on the link (armed, in ALT_HOLD, never
// turning): every MANUAL_CONTROL the adapter sends while it turns by stick and
// moves by timed thrust stays within max_thrust.
TEST(MavlinkVehicleTest, NoStickEverExceedsTheThrustLimit) {
  auto ap = mavlink::open_link(*mavlink::parse_link_spec("udp-listen:127.0.0.1:0", "test"));
  ASSERT_TRUE(ap.ok());
  MavlinkConfig c;
  c.link = *mavlink::parse_link_spec("udp-connect:127.0.0.1:" + std::to_string((*ap)->local_port()), "test");
  c.max_thrust = 0.3;
  c.timed_thrust = 0.3;
  c.turn_with = MavlinkConfig::TurnWith::kStick;
  Driven v(c);
  mavlink::Encoder autopilot(1, 1);
  mavlink::Parser heard;
  int manual = 0, worst = 0;
  auto serve = [&] {
    mavlink::Heartbeat h;
    h.type = mavlink::mav::kTypeSubmarine;
    h.autopilot = mavlink::mav::kAutopilotArdupilot;
    h.base_mode = mavlink::mav::kModeFlagSafetyArmed | mavlink::mav::kModeFlagCustomModeEnabled;
    h.custom_mode = mavlink::sub_mode::kAltHold;
    EXPECT_TRUE((*ap)->send(autopilot.encode(h)).ok());
    EXPECT_TRUE((*ap)->send(autopilot.encode(mavlink::Attitude{})).ok());
    std::uint8_t buf[2048];
    for (auto n = (*ap)->receive(buf, sizeof buf); n.ok() && *n > 0; n = (*ap)->receive(buf, sizeof buf)) {
      heard.push(buf, *n);
    }
    while (auto f = heard.next()) {
      if (f->msgid != mavlink::ManualControl::kId) continue;
      const auto m = mavlink::ManualControl::unpack(f->payload);
      ++manual;
      worst = std::max({worst, std::abs(m.x), std::abs(m.y), std::abs(m.r), 2 * std::abs(m.z - 500)});
    }
    return false;
  };
  v.until([&] { return serve() || v.adapter->state().faults.empty(); }, 5s);
  ASSERT_TRUE(v.adapter->state().faults.empty());
  ASSERT_TRUE(v.adapter->start(cmd("TURN_RIGHT", {170})).ok());  // never gets there: full stick asked for
  v.until(serve, 1500ms);
  v.adapter->stop();
  ASSERT_TRUE(v.adapter->start(cmd("FORWARD", {5})).ok());
  v.until(serve, 1500ms);
  EXPECT_GT(manual, 10);
  EXPECT_EQ(worst, 300);  // at the limit, never past it
}

TEST(MavlinkVehicleTest, ConfigurationErrorsNameTheKey) {
  MavlinkConfig c;
  c.max_thrust = 1.5;
  EXPECT_EQ(check_mavlink_config(c).message(), "mavlink: max_thrust must be in (0, 1], got 1.5");
  c = MavlinkConfig{};
  c.timed_thrust = 0.8;
  EXPECT_EQ(check_mavlink_config(c).message(), "mavlink: timed_thrust must be in (0, max_thrust 0.5], got 0.8");
  c = MavlinkConfig{};
  c.sysid = 1;
  EXPECT_NE(check_mavlink_config(c).message().find("sysid 1 is the autopilot's target_sysid"), std::string::npos);
  c = MavlinkConfig{};
  c.lights.channel = 40;
  EXPECT_NE(check_mavlink_config(c).message().find("lights.channel"), std::string::npos);
}

}  // namespace
}  // namespace afeis::vehicle
