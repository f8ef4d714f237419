// check_program: each rule, and the exact message a diver's console shows.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "afeis/vehicle/adapter.hpp"
#include "afeis/vehicle/sim.hpp"
#include "drive.hpp"

namespace afeis::vehicle {
namespace {

using testing::cmd;

std::string error_of(const interpreter::Program& program) {
  Status s = check_program(SimVehicle().capabilities(), program);
  return s.ok() ? "ok" : s.message();
}

TEST(CheckProgramTest, AcceptsThePapersWorkedExample) {
  interpreter::Program p;
  for (int i = 0; i < 3; ++i) {
    p.push_back(cmd("DOWN", 1.0));
    p.push_back(cmd("SNAPSHOT"));
  }
  EXPECT_EQ(error_of(p), "ok");
}

TEST(CheckProgramTest, AcceptsEveryCommandAtItsLimits) {
  EXPECT_EQ(error_of({cmd("FORWARD", 0.0), cmd("BACK", 100.0), cmd("LEFT", 2.5), cmd("RIGHT", 1.0),
                      cmd("UP", 0.0), cmd("DOWN", 100.0), cmd("TURN_LEFT", 360.0), cmd("TURN_RIGHT", 0.0),
                      cmd("SURFACE"), cmd("HOVER", 600.0), cmd("SNAPSHOT", 60.0), cmd("SNAPSHOT", 0.0),
                      cmd("CIRCLE"), cmd("CIRCLE", 0.1), cmd("CIRCLE", 50.0), cmd("GOTO", "LOC1"),
                      cmd("GOTO", "LOC2"), cmd("FOLLOW"), cmd("FOLLOW", 600.0), cmd("RETURN")}),
            "ok");
  EXPECT_EQ(error_of({}), "ok");
}

TEST(CheckProgramTest, NamesANumberAboveItsMaximum) {
  EXPECT_EQ(error_of({cmd("DOWN", 1.0), cmd("DOWN", 120.0)}),
            "command 2 (DOWN 120): argument 1 is 120 m, above the maximum 100 m");
  EXPECT_EQ(error_of({cmd("HOVER", 600.5)}), "command 1 (HOVER 600.5): argument 1 is 600.5 s, above the maximum 600 s");
}

TEST(CheckProgramTest, NamesANumberBelowItsMinimum) {
  EXPECT_EQ(error_of({cmd("SURFACE"), cmd("HOVER", 1.0), cmd("FORWARD", -2.0)}),
            "command 3 (FORWARD -2): argument 1 is -2 m, below the minimum 0 m");
  EXPECT_EQ(error_of({cmd("CIRCLE", 0.05)}), "command 1 (CIRCLE 0.05): argument 1 is 0.05 m, below the minimum 0.1 m");
}

TEST(CheckProgramTest, NamesAnUnknownCommand) {
  EXPECT_EQ(error_of({cmd("JUMP")}), "command 1 (JUMP): the vehicle has no command JUMP");
  EXPECT_EQ(error_of({cmd("UP", 1.0), cmd("fly", 3.0)}), "command 2 (fly 3): the vehicle has no command fly");
}

TEST(CheckProgramTest, NamesTheWrongArgumentCount) {
  EXPECT_EQ(error_of({cmd("DOWN")}), "command 1 (DOWN): takes 1 argument, got 0");
  EXPECT_EQ(error_of({interpreter::Command{"DOWN", {interpreter::Value::of(1.0), interpreter::Value::of(2.0)}}}),
            "command 1 (DOWN 1 2): takes 1 argument, got 2");
  EXPECT_EQ(error_of({cmd("SURFACE", 3.0)}), "command 1 (SURFACE 3): takes no arguments, got 1");
  EXPECT_EQ(error_of({interpreter::Command{"CIRCLE", {interpreter::Value::of(1.0), interpreter::Value::of(2.0)}}}),
            "command 1 (CIRCLE 1 2): takes 0 or 1 arguments, got 2");
}

TEST(CheckProgramTest, NamesANameWhereANumberIsExpected) {
  EXPECT_EQ(error_of({cmd("FORWARD", "LOC1")}), "command 1 (FORWARD LOC1): argument 1 is LOC1, expected a number in m");
}

TEST(CheckProgramTest, NamesANumberWhereANameIsExpected) {
  EXPECT_EQ(error_of({cmd("GOTO", 1.0)}), "command 1 (GOTO 1): argument 1 is 1, expected one of LOC1, LOC2");
}

TEST(CheckProgramTest, NamesANameThatIsNotAllowed) {
  EXPECT_EQ(error_of({cmd("GOTO", "LOC3")}), "command 1 (GOTO LOC3): argument 1 is LOC3, not one of LOC1, LOC2");
}

TEST(CheckProgramTest, RefusesNumbersThatAreNotFinite) {
  EXPECT_EQ(error_of({cmd("HOVER", std::numeric_limits<double>::infinity())}),
            "command 1 (HOVER inf): argument 1 is inf, not a finite number");
  EXPECT_EQ(error_of({cmd("HOVER", std::nan(""))}), "command 1 (HOVER nan): argument 1 is nan, not a finite number");
}

TEST(CheckProgramTest, ReportsTheFirstBrokenRuleOnly) {
  EXPECT_EQ(error_of({cmd("UP", 1.0), cmd("JUMP"), cmd("DOWN", 500.0)}),
            "command 2 (JUMP): the vehicle has no command JUMP");
}

TEST(CheckProgramTest, FollowsAnyCapabilitiesTable) {
  Capabilities caps;
  caps.kind = "test";
  caps.commands = {{"WINCH", 1, 2, {{"m", -5.0, 5.0, {}}, {"", 0.0, 0.0, {"SLOW", "FAST"}}}, ""},
                   {"BROKEN", 0, 2, {{"s", 0.0, 1.0, {}}}, ""}};  // fewer rules than max_args
  EXPECT_TRUE(check_program(caps, {{"WINCH", {interpreter::Value::of(-5.0)}}}).ok());
  EXPECT_TRUE(check_program(caps, {{"WINCH", {interpreter::Value::of(2.0), interpreter::Value::of(std::string("FAST"))}}}).ok());
  EXPECT_EQ(check_program(caps, {{"WINCH", {interpreter::Value::of(2.0), interpreter::Value::of(std::string("MEDIUM"))}}})
                .message(),
            "command 1 (WINCH 2 MEDIUM): argument 2 is MEDIUM, not one of SLOW, FAST");
  EXPECT_EQ(check_program(caps, {{"WINCH", {}}}).message(), "command 1 (WINCH): takes 1 or 2 arguments, got 0");
  EXPECT_EQ(check_program(caps, {{"BROKEN", {interpreter::Value::of(0.5), interpreter::Value::of(0.5)}}}).message(),
            "command 1 (BROKEN 0.5 0.5): argument 2 has no rule in the vehicle's capabilities");
}

TEST(CheckCommandTest, GivesTheRuleWithoutThePrefix) {
  EXPECT_EQ(check_command(SimVehicle().capabilities(), cmd("DOWN", 120.0)).message(),
            "argument 1 is 120 m, above the maximum 100 m");
  EXPECT_EQ(command_text({"GOTO", {interpreter::Value::of(std::string("LOC1"))}}), "GOTO LOC1");
  EXPECT_EQ(command_text(cmd("DOWN", 1.5)), "DOWN 1.5");
}

}  // namespace
}  // namespace afeis::vehicle
