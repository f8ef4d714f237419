// FOLLOW over DDS: the real `afeis interpreter` and `afeis vehicle` (sim, in
// real time) on a private domain; this test signs task 7 (SNAPSHOT 1;
// FOLLOW) as a camera would, then is the camera: it reads the vehicle's pose
// on vehicle/status, renders the synthetic diver swimming sideways as seen
// from there, segments the frame (tools/follow's DiverCamera) and publishes
// the glove's box on gesture/frames. The vehicle service feeds FOLLOW's
// servo from those frames and keeps the diver in view; when her hand is
// gone, FOLLOW ends as "lost the diver" and the vehicle holds. Every wait is
// bounded.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <string>

#include "afeis/follow/follow_loop.hpp"
#include "afeis/trials/trials.hpp"
#include "system.hpp"

namespace afeis::services {
namespace {

constexpr int kDomain = 56;  // docs/dds.md, "Test domains"

TEST(FollowTest, TaskSevensFollowKeepsTheDiverInViewOverDdsAndEndsWhenSheIsLost) {
  System sys("", kDomain);
  // The pose 20 times a second for the camera; the diver lost after 1.5 s (not 3: a shorter test).
  const std::string config =
      sys.state_dir().write("vehicle.yaml", "status_period_s: 0.05\nfollow:\n  lost_after_s: 1.5\n");
  sys.start({System::interpreter(),
             System::service("vehicle-sim-1", {"vehicle", "--adapter", "sim", "--id", "sim-1", "--config", config})});
  sys.wait_ready({"sim-1"});
  auto task = trials::find_task(kRoot + "/tests/interpreter/golden", 7);
  ASSERT_TRUE(task.ok()) << task.error().message;
  std::string signals;
  for (const auto& g : task->signals()) signals += g + " ";
  sys.sign(signals);
  auto status = [&]() -> const msg::VehicleStatus* {
    auto it = sys.observer().vehicles().find("sim-1");
    return it == sys.observer().vehicles().end() || !it->second.status ? nullptr : &*it->second.status;
  };
  ASSERT_TRUE(sys.wait_until([&](const Observer&) { return status() && status()->command_name() == "FOLLOW"; }, 15s))
      << "FOLLOW did not start";

  // The diver 0.9 m ahead of where the vehicle is now, swimming 0.8 m to
  // its right in 5 s and back in 5 s: 42 deg off the bow at the far end,
  // out of the 60 deg camera's view of a vehicle that does not turn.
  const msg::VehicleStatus s0 = *status();
  const double h = s0.heading() * 3.14159265358979323846 / 180.0;
  auto ahead_right = [&](double t, double fwd, double right) {
    return follow::Waypoint{t, s0.x() + fwd * std::cos(h) - right * std::sin(h),
                            s0.y() + fwd * std::sin(h) + right * std::cos(h), s0.depth()};
  };
  const follow::DiverPath path{"sideways", {ahead_right(0, 0.9, 0), ahead_right(5, 0.9, 0.8), ahead_right(10, 0.9, 0)}};
  follow::LoopConfig lc;
  auto camera = follow::DiverCamera::create(lc);
  ASSERT_TRUE(camera.ok()) << camera.error().message;

  int frames = 0, found = 0, in_band = 0;
  double travel = 0.0, far = 0.0, turn = 0.0;
  const auto start = std::chrono::steady_clock::now();
  auto shoot = [&](double t, bool hand) {
    const msg::VehicleStatus& s = *status();
    vehicle::VehicleState pose;
    pose.x = s.x();
    pose.y = s.y();
    pose.depth = s.depth();
    pose.heading = s.heading();
    auto shot = (*camera)->shoot(pose, path.at(t), t);
    ASSERT_TRUE(shot.ok()) << shot.error().message;
    msg::GestureFrame f;
    f.class_index(-1);  // a glove, not a gesture: the interpreter has nothing to confirm
    f.width(static_cast<std::uint16_t>((*camera)->width()));
    f.height(static_cast<std::uint16_t>((*camera)->height()));
    if (hand && shot->found) {
      f.hand().x(shot->x);
      f.hand().y(shot->y);
      f.hand().width(shot->width);
      f.hand().height(shot->height);
    }
    sys.publish_frame(f);
    ++frames;
    found += shot->found ? 1 : 0;
    in_band += shot->distance >= 0.5 && shot->distance <= 1.5 ? 1 : 0;
    far = std::max(far, shot->distance);
  };
  // 10 frames a second for 10 s; between frames the observer takes the status.
  double px = s0.x(), py = s0.y();
  for (int i = 0; i < 100; ++i) {
    const auto due = start + std::chrono::milliseconds(100 * i);
    sys.wait_until([&](const Observer&) { return std::chrono::steady_clock::now() >= due; }, 200ms);
    shoot(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), true);
    travel += std::hypot(status()->x() - px, status()->y() - py);
    turn = std::max(turn, std::remainder(status()->heading() - s0.heading(), 360.0));
    px = status()->x();
    py = status()->y();
  }
  std::cout << "follow over DDS: " << found << " of " << frames << " frames with the hand, " << in_band
            << " within 0.5-1.5 m (farthest " << far << " m), the vehicle turned up to " << turn << " deg right and travelled " << travel << " m\n";
  EXPECT_GE(found, frames * 9 / 10) << found << " of " << frames << " frames with the hand";
  EXPECT_GE(in_band, frames * 9 / 10) << "the farthest " << far << " m";
  EXPECT_GT(turn, 20.0) << "the vehicle turned after her (she was 42 deg to the right)";
  EXPECT_EQ(status()->command_name(), "FOLLOW");

  // The hand gone (frames without a box): FOLLOW fails after lost_after_s.
  const auto gone = std::chrono::steady_clock::now();
  std::string reason;
  ASSERT_TRUE(sys.wait_until([&](const Observer& o) {
    for (const auto& [id, p] : o.programs()) {
      for (const auto& a : p.ack_log) {
        if (a.kind() == msg::ACK_ABORTED) reason = a.reason().to_string();
      }
    }
    if (reason.empty()) shoot(10.0, false);
    return !reason.empty();
  }, 10s)) << "FOLLOW never ended";
  const double after = std::chrono::duration<double>(std::chrono::steady_clock::now() - gone).count();
  EXPECT_EQ(reason, "failed: command 2 (FOLLOW): lost the diver: no hand seen for 1.5 s");
  EXPECT_GT(after, 1.0);
  EXPECT_LT(after, 4.5);
}

}  // namespace
}  // namespace afeis::services
