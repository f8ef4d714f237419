// FOLLOW's closed loop in simulation (tools/follow, docs/follow.md): task 7's
// program, read from its golden file, runs on the simulated vehicle while the
// synthetic diver swims; the camera renders the diver from the vehicle's pose
// and the segmentation finds the glove. Following keeps her in view and at
// distance; holding station (the control) loses her; a diver who swims off
// faster than the vehicle can follow ends FOLLOW as lost.
#include <gtest/gtest.h>

#include <string>

#include "afeis/follow/follow_loop.hpp"
#include "afeis/interpreter/interpreter.hpp"
#include "afeis/interpreter/keymap.hpp"
#include "afeis/trials/trials.hpp"

namespace afeis::follow {
namespace {

namespace ip = afeis::interpreter;

// Task 7 as the diver signs it: the golden file's signals through the interpreter with its keymaps.
ip::Program task7() {
  auto task = trials::find_task(std::string(AFEIS_SOURCE_DIR) + "/tests/interpreter/golden", 7);
  EXPECT_TRUE(task.ok()) << task.error().message;
  if (!task.ok()) return {};
  auto keymaps = ip::load_keymap_set(std::string(AFEIS_SOURCE_DIR) + "/" + task->keymaps);
  EXPECT_TRUE(keymaps.ok()) << keymaps.error().message;
  if (!keymaps.ok()) return {};
  ip::Interpreter interpreter(std::move(*keymaps));
  ip::Program program;
  for (const std::string& g : task->signals()) {
    for (const ip::Event& e : interpreter.feed(g).events) {
      if (e.kind == ip::Event::Kind::kProgram) program = e.program;
    }
  }
  return program;
}

const DiverPath& path(const std::string& name) {
  static const std::vector<DiverPath> paths = standard_paths();
  for (const DiverPath& p : paths) {
    if (p.name == name) return p;
  }
  ADD_FAILURE() << "no path " << name;
  return paths.front();
}

TEST(FollowLoopTest, TaskSevensFollowKeepsTheSwimmingDiverInViewWhereHoldingStationLosesHer) {
  const ip::Program program = task7();
  ASSERT_EQ(program.size(), 2u);
  ASSERT_EQ(program[1].name, "FOLLOW");
  ASSERT_TRUE(program[1].args.empty()) << "task 7 follows until the next program or ABORT";

  LoopConfig c;
  c.program = program;
  c.duration_s = 30.0;  // of the path's 50: 2.5 m to the east at 0.1 m/s, and 0.5 m back
  auto follow = run_follow_loop(c, path("sideways"));
  ASSERT_TRUE(follow.ok()) << follow.error().message;
  EXPECT_EQ(follow->frames, 300);
  EXPECT_GE(follow->in_view(), 0.9) << follow->frames_with_hand << " of " << follow->frames;
  EXPECT_GE(follow->in_band(), 0.9) << "distance " << follow->min_distance << " to " << follow->max_distance;
  EXPECT_EQ(follow->ended, "") << "FOLLOW without a time is still running";
  EXPECT_GT(follow->vehicle_travel, 1.0);

  // The control: the same swim in front of a vehicle that only holds station.
  c.program = {program[0], ip::Command{"HOVER", {ip::Value::of(600.0)}}};
  auto hold = run_follow_loop(c, path("sideways"));
  ASSERT_TRUE(hold.ok()) << hold.error().message;
  EXPECT_LT(hold->in_view(), 0.5) << hold->frames_with_hand << " of " << hold->frames;
  EXPECT_GT(hold->max_distance, 2.0);
  EXPECT_EQ(hold->vehicle_travel, 0.0);
}

TEST(FollowLoopTest, FollowingDownAndAwayKeepsTheDiverInViewToo) {
  LoopConfig c;  // task 7's program by default
  c.seed = 2;
  c.duration_s = 30.0;
  auto r = run_follow_loop(c, path("diagonal"));  // 1.5 m east, 1 m further, 1 m deeper, and a fifth of the way back
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_GE(r->in_view(), 0.9) << r->frames_with_hand << " of " << r->frames;
  EXPECT_GE(r->in_band(), 0.9) << "distance " << r->min_distance << " to " << r->max_distance;
  EXPECT_EQ(r->ended, "");
}

TEST(FollowLoopTest, ADiverWhoSwimsOffFasterThanTheVehicleIsLostAndFollowEnds) {
  LoopConfig c;
  c.duration_s = 12.0;
  // 4 m to the side in 2 s: out of the frame long before the vehicle turns.
  const DiverPath dash{"dash", {{0, 0.9, 0.0, 2.0}, {2, 0.9, 4.0, 2.0}}};
  auto r = run_follow_loop(c, dash);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->ended, "failed follow #1: command 2 (FOLLOW): lost the diver: no hand seen for 3 s");
  EXPECT_LT(r->in_view(), 0.3);
}

}  // namespace
}  // namespace afeis::follow
