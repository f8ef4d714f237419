// The executor on the simulated vehicle, in simulated time (50 ms ticks):
// programs in order, the events a service acks, abort, failures.
#include "afeis/vehicle/executor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "afeis/vehicle/sim.hpp"
#include "drive.hpp"

namespace afeis::vehicle {
namespace {

using testing::cmd;
using testing::lines;
using testing::run_ticks;
using testing::run_until_idle;
using testing::Timed;
using Kind = ExecEvent::Kind;

interpreter::Program worked_example() {
  interpreter::Program p;
  for (int i = 0; i < 3; ++i) {
    p.push_back(cmd("DOWN", 1.0));
    p.push_back(cmd("SNAPSHOT"));
  }
  return p;
}

// The simulator with capabilities the test changes while it runs, as a real
// vehicle's do (GOTO only while there is a position estimate).
class ChangingSim : public SimVehicle {
 public:
  Capabilities capabilities() const override { return capabilities_now; }
  // Takes `name` out of the capabilities.
  void drop(const std::string& name) {
    auto& c = capabilities_now.commands;
    c.erase(std::remove_if(c.begin(), c.end(), [&](const CommandSpec& s) { return s.name == name; }), c.end());
  }
  Capabilities capabilities_now = SimVehicle().capabilities();
};

double time_of(const std::vector<Timed>& events, const std::string& line) {
  for (const Timed& e : events) {
    if (to_string(e.event) == line) return e.t;
  }
  ADD_FAILURE() << "no event " << line;
  return -1.0;
}

TEST(ExecutorTest, RunsThePapersWorkedExample) {
  SimVehicle sim;
  Executor exec(sim);
  EXPECT_EQ(exec.submit("diver/1", worked_example()), (ExecEvent{Kind::kAccepted, "diver/1", -1, ""}));
  const std::vector<Timed> events = run_until_idle(exec, sim);
  EXPECT_EQ(lines(events), (std::vector<std::string>{"started diver/1 #0", "started diver/1 #1", "started diver/1 #2",
                                                     "started diver/1 #3", "started diver/1 #4", "started diver/1 #5",
                                                     "completed diver/1"}));
  EXPECT_NEAR(sim.state().depth, 3.0, 0.01);
  EXPECT_EQ(sim.state().snapshots, 3);
  EXPECT_EQ(sim.feedback_log(), std::vector<Feedback>{Feedback::kProgramAccepted});

  // DOWN 1 at 0.3 m/s is 3.3 s; a photo 0.5 s; each command at least a tick.
  const double down = time_of(events, "started diver/1 #1") - time_of(events, "started diver/1 #0");
  EXPECT_GT(down, 2.0);
  EXPECT_LT(down, 6.0);
  EXPECT_NEAR(down, 1.0 / 0.3, 0.11);
  const double photo = time_of(events, "started diver/1 #2") - time_of(events, "started diver/1 #1");
  EXPECT_NEAR(photo, 0.5, 0.11);
  EXPECT_NEAR(events.back().t, 3.0 * (1.0 / 0.3 + 0.5), 0.5);
}

TEST(ExecutorTest, ReportsWhatRunsAndWhatWaits) {
  SimVehicle sim;
  Executor exec(sim);
  EXPECT_TRUE(exec.idle());
  EXPECT_EQ(exec.running_command(), -1);
  exec.submit("a", {cmd("FORWARD", 1.0), cmd("HOVER", 1.0)});
  exec.submit("b", {cmd("DOWN", 1.0)});
  EXPECT_FALSE(exec.idle());
  EXPECT_EQ(exec.queue_length(), 2u);
  EXPECT_EQ(exec.running_program(), "") << "nothing starts before a tick";

  EXPECT_EQ(lines(exec.tick(0.05)), std::vector<std::string>{"started a #0"});
  EXPECT_EQ(exec.running_program(), "a");
  EXPECT_EQ(exec.running_command(), 0);
  EXPECT_EQ(exec.running_command_name(), "FORWARD");
  EXPECT_EQ(exec.queue_length(), 1u);

  run_ticks(exec, 41);  // FORWARD 1 takes 2 s
  EXPECT_EQ(exec.running_command(), 1);
  EXPECT_EQ(exec.running_command_name(), "HOVER");
}

TEST(ExecutorTest, RunsProgramsOneAfterAnother) {
  SimVehicle sim;
  Executor exec(sim);
  exec.submit("a", {cmd("FORWARD", 1.0)});
  exec.submit("b", {cmd("DOWN", 1.0)});
  std::vector<Timed> events;
  while (!exec.idle()) {
    for (ExecEvent& e : exec.tick(0.05)) events.push_back({e, sim.sim_time()});
    if (exec.running_program() == "a") {
      ASSERT_EQ(sim.state().depth, 0.0) << "b must not move during a";
    }
    ASSERT_LT(sim.sim_time(), 100.0);
  }
  EXPECT_EQ(lines(events),
            (std::vector<std::string>{"started a #0", "completed a", "started b #0", "completed b"}));
  EXPECT_EQ(time_of(events, "completed a"), time_of(events, "started b #0")) << "the next program starts in the same tick";
  EXPECT_NEAR(sim.state().x, 1.0, 1e-9);
  EXPECT_NEAR(sim.state().depth, 1.0, 1e-9);
}

TEST(ExecutorTest, RejectsAProgramTheVehicleCannotRunAndNeverRunsIt) {
  SimVehicle sim;
  Executor exec(sim);
  EXPECT_EQ(exec.submit("p", {cmd("DOWN", 1.0), cmd("DOWN", 120.0)}),
            (ExecEvent{Kind::kRejected, "p", -1, "command 2 (DOWN 120): argument 1 is 120 m, above the maximum 100 m"}));
  EXPECT_TRUE(exec.idle());
  EXPECT_EQ(exec.queue_length(), 0u);
  EXPECT_TRUE(run_ticks(exec, 200).empty());
  EXPECT_EQ(sim.state().depth, 0.0);
  EXPECT_EQ(sim.feedback_log(), std::vector<Feedback>{Feedback::kProgramRejected});
}

TEST(ExecutorTest, RejectsMissingAndDuplicateIds) {
  SimVehicle sim;
  Executor exec(sim);
  EXPECT_EQ(exec.submit("", {cmd("SURFACE")}).reason, "the program has no id");
  EXPECT_EQ(exec.submit("a", {cmd("HOVER", 10.0)}).kind, Kind::kAccepted);
  EXPECT_EQ(exec.submit("b", {cmd("HOVER", 10.0)}).kind, Kind::kAccepted);
  EXPECT_EQ(exec.submit("b", {cmd("SURFACE")}).reason, "program b is already queued");
  exec.tick(0.05);
  EXPECT_EQ(exec.submit("a", {cmd("SURFACE")}).reason, "program a is already running");
  EXPECT_EQ(exec.queue_length(), 1u);
}

TEST(ExecutorTest, RejectsBeyondAFullQueue) {
  SimVehicle sim;
  Executor exec(sim);
  for (std::size_t i = 0; i < Executor::kMaxQueued; ++i) {
    ASSERT_EQ(exec.submit("p" + std::to_string(i), {cmd("HOVER", 1.0)}).kind, Kind::kAccepted);
  }
  EXPECT_EQ(exec.submit("one more", {cmd("HOVER", 1.0)}).reason, "the queue is full (64 programs waiting)");
}

TEST(ExecutorTest, AbortStopsMotionAtOnceAndDropsRunningAndQueuedPrograms) {
  SimVehicle sim;
  Executor exec(sim);
  exec.submit("a", {cmd("DOWN", 10.0), cmd("SNAPSHOT")});
  exec.submit("b", {cmd("FORWARD", 1.0)});
  exec.submit("c", {cmd("SURFACE")});
  while (sim.state().depth < 1.0) {
    exec.tick(0.05);
    ASSERT_LT(sim.sim_time(), 100.0);
  }
  EXPECT_EQ(exec.abort("ABORT from the diver"),
            (std::vector<ExecEvent>{{Kind::kAborted, "a", 0, "ABORT from the diver"},
                                    {Kind::kAborted, "b", -1, "ABORT from the diver"},
                                    {Kind::kAborted, "c", -1, "ABORT from the diver"}}));
  EXPECT_TRUE(exec.idle());
  EXPECT_EQ(exec.running_program(), "");
  const VehicleState held = sim.state();
  EXPECT_TRUE(run_ticks(exec, 400).empty()) << "nothing runs after an abort";
  EXPECT_EQ(sim.state().depth, held.depth) << "depth stops changing at the abort";
  EXPECT_EQ(sim.state().x, held.x);
  EXPECT_EQ(sim.state().snapshots, 0);

  // The vehicle takes new programs afterwards.
  exec.submit("d", {cmd("UP", 1.0)});
  const std::vector<Timed> events = run_until_idle(exec, sim);
  EXPECT_EQ(lines(events), (std::vector<std::string>{"started d #0", "completed d"}));
  EXPECT_NEAR(sim.state().depth, held.depth - 1.0, 1e-9);
}

TEST(ExecutorTest, AbortWhenIdleReportsNothing) {
  SimVehicle sim;
  Executor exec(sim);
  EXPECT_TRUE(exec.abort().empty());
  EXPECT_TRUE(exec.idle());
}

TEST(ExecutorTest, AbortEndsIntervalPhotos) {
  SimVehicle sim;
  Executor exec(sim);
  exec.submit("a", {cmd("SNAPSHOT", 1.0), cmd("HOVER", 100.0)});
  run_ticks(exec, 60);
  const int photos = sim.state().snapshots;
  EXPECT_GE(photos, 2);
  exec.abort();
  run_ticks(exec, 200);
  EXPECT_EQ(sim.state().snapshots, photos);
}

TEST(ExecutorTest, AFailedCommandDropsTheRestOfItsProgramAndTheQueueGoesOn) {
  SimConfig c;
  c.max_depth = 2.0;
  SimVehicle sim(c);
  Executor exec(sim);
  exec.submit("a", {cmd("DOWN", 1.5), cmd("DOWN", 1.0), cmd("SNAPSHOT")});
  exec.submit("b", {cmd("UP", 0.5), cmd("SNAPSHOT")});
  const std::vector<Timed> events = run_until_idle(exec, sim);
  EXPECT_EQ(lines(events),
            (std::vector<std::string>{"started a #0", "started a #1",
                                      "failed a #1: command 2 (DOWN 1): reached the maximum depth 2 m, 0.5 m short",
                                      "started b #0", "started b #1", "completed b"}));
  EXPECT_EQ(sim.state().snapshots, 1) << "a's SNAPSHOT never ran";
  EXPECT_NEAR(sim.state().depth, 1.5, 1e-9);
}

TEST(ExecutorTest, ACommandTheAdapterRefusesToStartFailsTheProgram) {
  SimConfig c;
  c.battery_drain = 0.5;  // empty after 2 s
  SimVehicle sim(c);
  Executor exec(sim);
  exec.submit("a", {cmd("HOVER", 10.0)});
  exec.submit("b", {cmd("SURFACE")});
  const std::vector<Timed> events = run_until_idle(exec, sim);
  EXPECT_EQ(lines(events), (std::vector<std::string>{"started a #0", "failed a #0: command 1 (HOVER 10): battery empty",
                                                     "failed b #0: command 1 (SURFACE): battery empty"}));
}

TEST(ExecutorTest, ChecksEachProgramAgainstTheCapabilitiesAsTheyAreWhenItIsSubmitted) {
  ChangingSim sim;
  Executor exec(sim);  // made while GOTO is offered
  sim.drop("GOTO");
  EXPECT_EQ(exec.submit("a", {cmd("GOTO", "LOC1")}),
            (ExecEvent{Kind::kRejected, "a", -1, "command 1 (GOTO LOC1): the vehicle has no command GOTO"}));
  sim.capabilities_now = SimVehicle().capabilities();  // offered again
  EXPECT_EQ(exec.submit("b", {cmd("GOTO", "LOC1")}).kind, Kind::kAccepted);
  const std::vector<Timed> events = run_until_idle(exec, sim);
  EXPECT_EQ(lines(events), (std::vector<std::string>{"started b #0", "completed b"}));
}

TEST(ExecutorTest, ACommandTheVehicleNoLongerAcceptsWhenItsTurnComesFailsTheProgram) {
  ChangingSim sim;
  Executor exec(sim);
  EXPECT_EQ(exec.submit("a", {cmd("FORWARD", 1.0), cmd("GOTO", "LOC1")}).kind, Kind::kAccepted);
  EXPECT_EQ(lines(exec.tick(0.05)), std::vector<std::string>{"started a #0"});
  sim.drop("GOTO");  // while FORWARD runs: GOTO is checked again when it starts
  const std::vector<Timed> events = run_until_idle(exec, sim);
  EXPECT_EQ(lines(events),
            (std::vector<std::string>{"failed a #1: command 2 (GOTO LOC1): the vehicle has no command GOTO"}));
  EXPECT_NEAR(sim.state().x, 1.0, 1e-9) << "FORWARD ran, GOTO never started";
}

TEST(ExecutorTest, FollowWithoutATimeGivesWayToTheNextProgram) {
  SimConfig c;
  c.follow.lost_after_s = 1000.0;  // no diver here: FOLLOW would end as "lost" after 3 s
  SimVehicle sim(c);
  Executor exec(sim);
  exec.submit("a", {cmd("FOLLOW"), cmd("SNAPSHOT")});
  EXPECT_EQ(lines(run_ticks(exec, 2000)), std::vector<std::string>{"started a #0"}) << "follows for 100 s and on";
  EXPECT_EQ(exec.running_command_name(), "FOLLOW");
  exec.submit("b", {cmd("DOWN", 1.0)});
  const std::vector<Timed> events = run_until_idle(exec, sim);
  EXPECT_EQ(lines(events),
            (std::vector<std::string>{"started a #1", "completed a", "started b #0", "completed b"}));
  EXPECT_EQ(sim.state().snapshots, 1);
  EXPECT_NEAR(sim.state().depth, 1.0, 1e-9);
}

TEST(ExecutorTest, ReturnGoesBackToWhereItsOwnProgramStarted) {
  SimVehicle sim;
  Executor exec(sim);
  exec.submit("a", {cmd("FORWARD", 3.0)});
  exec.submit("b", {cmd("RIGHT", 2.0), cmd("DOWN", 1.0), cmd("RETURN")});
  run_until_idle(exec, sim);
  EXPECT_NEAR(sim.state().x, 3.0, 1e-9);
  EXPECT_NEAR(sim.state().y, 0.0, 1e-9);
  EXPECT_NEAR(sim.state().depth, 0.0, 1e-9);
}

TEST(ExecutorTest, IntervalPhotosLastForTheRestOfTheProgram) {
  SimVehicle sim;
  Executor exec(sim);
  exec.submit("a", {cmd("SNAPSHOT", 1.0), cmd("HOVER", 5.2)});
  run_until_idle(exec, sim);
  EXPECT_EQ(sim.state().snapshots, 6);  // one, then one a second during 5.2 s
  run_ticks(exec, 200);
  EXPECT_EQ(sim.state().snapshots, 6) << "they end with the program";
}

TEST(ExecutorTest, AnEmptyProgramCompletesInTheNextTick) {
  SimVehicle sim;
  Executor exec(sim);
  EXPECT_EQ(exec.submit("empty", {}).kind, Kind::kAccepted);
  EXPECT_EQ(lines(exec.tick(0.05)), std::vector<std::string>{"completed empty"});
  EXPECT_TRUE(exec.idle());
}

}  // namespace
}  // namespace afeis::vehicle
