// The console's core without DDS: samples in, the lines a person reads and
// the picture the demo checks out.
#include <gtest/gtest.h>

#include "console_core.hpp"
#include "convert.hpp"

namespace afeis::services {
namespace {

msg::Program program(const std::string& id, const std::string& to, const std::string& command, double arg) {
  msg::Program p;
  p.program_id(id);
  p.vehicle_id(to);
  p.kind(msg::PROGRAM_EXECUTE);
  p.interpreter_id("i");
  interpreter::Command c{command, {interpreter::Value::of(arg)}};
  to_msg(interpreter::Program{c}, &p.commands());
  return p;
}

msg::ProgramAck ack(const std::string& vehicle, const std::string& id, msg::AckKind kind) {
  msg::ProgramAck a;
  a.vehicle_id(vehicle);
  a.program_id(id);
  a.kind(kind);
  return a;
}

TEST(ConsoleCoreTest, AGestureChangeIsOneLineAndARepeatedFrameNone) {
  ConsoleCore c;
  msg::GestureVocabulary v;
  v.source_id("cam");
  v.model("m.afm (10 bytes)");
  v.classes().push_back("A");
  v.classes().push_back("B");
  EXPECT_EQ(c.on_vocabulary(v), std::vector<std::string>{"camera cam: model m.afm (10 bytes), 2 gestures"});
  msg::GestureFrame f;
  f.source_id("cam");
  f.class_index(1);
  f.confidence(0.9f);
  const auto lines = c.on_frame(f);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines.front().rfind("camera cam: B (0.90)", 0), 0u) << lines.front();
  EXPECT_TRUE(c.on_frame(f).empty());
  EXPECT_EQ(c.frames(), 2u);
  // The same gesture by the left hand (a recognizer with a left-hand model) is a change.
  f.handedness("left");
  const auto left = c.on_frame(f);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left.front().rfind("camera cam: B (left, 0.90)", 0), 0u) << left.front();
  f.handedness("right");
  ASSERT_EQ(c.on_frame(f).size(), 1u);
  EXPECT_EQ(c.on_frame(f).size(), 0u);
}

TEST(ConsoleCoreTest, ExecutedCountsCompletedProgramsWhicheverCameFirst) {
  ConsoleCore c;
  // The ack may arrive before the program (different topics).
  c.on_ack(ack("sim-1", "i/1", msg::ACK_COMPLETED));
  EXPECT_TRUE(c.executed("sim-1").empty());
  EXPECT_EQ(c.on_program(program("i/1", "*", "DOWN", 1)),
            std::vector<std::string>{"program i/1 → all vehicles: DOWN 1"});
  EXPECT_TRUE(c.on_program(program("i/1", "*", "DOWN", 1)).empty());  // a durable redelivery
  c.on_program(program("i/2", "sim-1", "UP", 2));
  c.on_ack(ack("sim-1", "i/2", msg::ACK_ABORTED));
  EXPECT_EQ(describe(c.executed("sim-1")), "DOWN 1");
  EXPECT_EQ(c.vehicles().at("sim-1").aborted, std::vector<std::string>{"i/2"});
}

// An idle vehicle's status.
msg::VehicleStatus idle_status(const std::string& id) {
  msg::VehicleStatus s;
  s.vehicle_id(id);
  s.mode(msg::MODE_IDLE);
  s.command_index(-1);
  return s;
}

TEST(ConsoleCoreTest, AVehicleLostAndBackIsSaidOnceEach) {
  ConsoleCore c;
  const msg::VehicleStatus s = idle_status("sim-1");
  EXPECT_EQ(c.on_status(s).size(), 1u);
  EXPECT_TRUE(c.on_status(s).empty());
  EXPECT_EQ(c.on_liveliness("sim-1", false), std::vector<std::string>{"vehicle sim-1: LOST (liveliness lost)"});
  EXPECT_TRUE(c.on_liveliness("sim-1", false).empty());
  EXPECT_FALSE(c.vehicles().at("sim-1").alive);
  EXPECT_EQ(c.summary().back().find("[LOST]") != std::string::npos, true);
  EXPECT_EQ(c.on_liveliness("sim-1", true), std::vector<std::string>{"vehicle sim-1: back"});
}

// A mended tether: the first status comes before the liveliness event.
TEST(ConsoleCoreTest, AStatusAfterALossSaysTheVehicleIsBack) {
  ConsoleCore c;
  const msg::VehicleStatus s = idle_status("sim-1");
  c.on_status(s);
  c.on_liveliness("sim-1", false);
  const auto lines = c.on_status(s);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "vehicle sim-1: back");
  EXPECT_EQ(lines[1].rfind("vehicle sim-1: IDLE", 0), 0u) << lines[1];
  EXPECT_TRUE(c.on_liveliness("sim-1", true).empty());  // said once
  EXPECT_TRUE(c.vehicles().at("sim-1").alive);
}

TEST(ConsoleCoreTest, ADeadVehicleIsGoneAndOnlyItsNextStatusBringsItBack) {
  ConsoleCore c;
  msg::VehicleStatus s;
  s.vehicle_id("sim-1");
  s.mode(msg::MODE_IDLE);
  c.on_status(s);
  c.on_liveliness("sim-1", false);
  EXPECT_EQ(c.on_writer_removed("sim-1"), std::vector<std::string>{"vehicle sim-1: gone (its status writer was removed)"});
  EXPECT_FALSE(c.vehicles().at("sim-1").alive);
  EXPECT_FALSE(c.on_status(s).empty());  // a new writer wrote: it is back
  EXPECT_TRUE(c.vehicles().at("sim-1").alive);
}

TEST(ConsoleCoreTest, ASampleWithABadIdIsSaidOnceAndKeptOutOfThePicture) {
  ConsoleCore c;
  msg::VehicleStatus s;
  s.vehicle_id("../../etc/evil");
  const auto first = c.on_status(s);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].rfind("ignored: a vehicle/status sample's vehicle_id: '../../etc/evil'", 0), 0u) << first[0];
  EXPECT_TRUE(c.on_status(s).empty());
  EXPECT_TRUE(c.vehicles().empty());
}

}  // namespace
}  // namespace afeis::services
