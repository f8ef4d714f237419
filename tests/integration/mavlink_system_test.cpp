// The MAVLink vehicle in the whole system over real DDS: `afeis vehicle
// --adapter mavlink` driving the fake ArduSub (tests/peers/mavlink,
// node-mavlink) over TCP: ABORT, a cut heartbeat and a refused arm are signed
// by this test as a camera, and the fake's own state says what the vehicle
// did. The paper's tasks through the whole system: mavlink_demo_test.cpp.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "fake_ardusub.hpp"
#include "system.hpp"

namespace afeis::services {
namespace {

using namespace std::chrono_literals;
using afeis::testing::FakeArduSub;

// `afeis vehicle --adapter mavlink` on the fake's TCP port.
ServiceSpec mavlink_vehicle(const FakeArduSub& fake, const std::string& id = "bluerov-1") {
  return System::service("vehicle-" + id, {"vehicle", "--adapter", "mavlink", "--id", id, "--link",
                                           "tcp:127.0.0.1:" + std::to_string(fake.port())});
}

const msg::VehicleStatus* status_of(const Observer& o, const std::string& id) {
  auto v = o.vehicles().find(id);
  return v == o.vehicles().end() || !v->second.status ? nullptr : &*v->second.status;
}

bool has_fault(const msg::VehicleStatus* s, const std::string& text) {
  if (s == nullptr) return false;
  for (const auto& f : s->faults()) {
    if (f.to_string().find(text) != std::string::npos) return true;
  }
  return false;
}

// The field keymap: A BEGIN, B END, D CMD_SEP, palm ABORT, thumb_down DOWN.

TEST(MavlinkSystemTest, AbortMidDiveHoldsTheDepthWithinHalfASecond) {
  FakeArduSub fake;
  System sys;
  sys.start({mavlink_vehicle(fake), System::interpreter()});
  sys.wait_ready({"bluerov-1"});
  sys.sign("A 1 A thumb_down 9 B");  // DOWN 9
  ASSERT_TRUE(sys.wait_until([&](const Observer&) { return fake.state("depth") > 1.0; }, 30s)) << fake.state();
  sys.sign("palm");  // ABORT
  // The vehicle acks the abort as it stops the autopilot.
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return o.vehicles().at("bluerov-1").aborted.size() == 1; }, 5s));
  const double at_abort = fake.state("depth");
  // Half a second later the fake autopilot no longer descends (vz down positive) ...
  sys.wait_until([](const Observer&) { return false; }, 500ms);
  EXPECT_LE(fake.state("vz"), 0.02) << fake.state();
  EXPECT_LT(at_abort, 8.0);
  // ... and holds the depth it was stopped at.
  double deepest = 0;
  sys.wait_until([&](const Observer&) {
    deepest = std::max(deepest, fake.state("depth"));
    return false;
  }, 3s);
  EXPECT_LT(deepest, at_abort + 0.25) << fake.state();
  EXPECT_NEAR(fake.state("depth"), at_abort, 0.15) << fake.state();
  EXPECT_EQ(fake.state("armed"), 1);
  EXPECT_EQ(fake.state("mode"), 2);  // ALT_HOLD
  const auto* s = status_of(sys.observer(), "bluerov-1");
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->mode(), msg::MODE_HOLDING);
}

TEST(MavlinkSystemTest, TheAutopilotsHeartbeatCutForFiveSecondsIsAFaultAndTheServiceRecovers) {
  FakeArduSub fake({"--mute-s", "5"});
  System sys;
  sys.start({mavlink_vehicle(fake), System::interpreter()});
  sys.wait_ready({"bluerov-1"});
  sys.sign("A 1 A thumb_down 9 B");  // DOWN 9
  ASSERT_TRUE(sys.wait_until([&](const Observer&) { return fake.state("depth") > 0.5; }, 30s));
  fake.signal(SIGUSR1);  // the fake says nothing for 5 s
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    const auto* s = status_of(o, "bluerov-1");
    return s && s->mode() == msg::MODE_FAULT && has_fault(s, "autopilot heartbeat lost");
  }, 5s)) << sys.log();
  // The running program failed with that reason; the service stays alive.
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return o.vehicles().at("bluerov-1").aborted.size() == 1; }, 3s));
  EXPECT_NE(sys.log().find("autopilot heartbeat lost"), std::string::npos);
  EXPECT_TRUE(sys.observer().vehicles().at("bluerov-1").alive);
  // Back: the fault clears, and the next program runs.
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    const auto* s = status_of(o, "bluerov-1");
    return s && s->mode() != msg::MODE_FAULT;
  }, 8s)) << sys.log();
  EXPECT_NE(sys.log().find("heartbeat back"), std::string::npos) << sys.log();
  sys.sign("A 1 A thumb_down 1 B");  // DOWN 1
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return o.vehicles().at("bluerov-1").completed.size() == 1; }, 40s))
      << sys.log();
}

TEST(MavlinkSystemTest, ARefusedArmIsReportedWithTheAutopilotsReason) {
  FakeArduSub fake({"--refuse-arm", "Check depth sensor"});
  System sys;
  sys.start({mavlink_vehicle(fake), System::interpreter()});
  sys.wait_ready({"bluerov-1"});
  sys.sign("A 1 A thumb_down 1 B");  // DOWN 1
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return o.vehicles().at("bluerov-1").aborted.size() == 1; }, 20s))
      << sys.log();
  const std::string log = sys.log();
  EXPECT_NE(log.find("arming refused by the autopilot (FAILED): PreArm: Check depth sensor"), std::string::npos) << log;
  EXPECT_NE(log.find("autopilot: PreArm: Check depth sensor"), std::string::npos) << log;
  EXPECT_EQ(fake.state("armed"), 0);
  EXPECT_EQ(fake.state("depth"), 0);
}

TEST(MavlinkSystemTest, APositionEstimateIsPublishedAsCapabilities) {
  FakeArduSub fake({"--position"});
  System sys;
  sys.start({mavlink_vehicle(fake), System::interpreter()});
  sys.wait_ready({"bluerov-1"});
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    const auto& c = o.vehicles().at("bluerov-1").capabilities;
    if (!c) return false;
    for (const auto& cmd : c->commands) {
      if (cmd.name == "GOTO") return false;  // no locations configured: GOTO is not offered
      if (cmd.name == "RETURN") return true;
    }
    return false;
  }, 10s)) << sys.log();
}

}  // namespace
}  // namespace afeis::services
