// The hand rasterizer: occlusion both ways, exact depths through the
// pinhole, the glove's box, buffer reuse, determinism.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "afeis/synth/hand.hpp"
#include "afeis/synth/hand_render.hpp"

namespace afeis::synth {
namespace {

cv::Point project(const Camera& c, const Eigen::Vector3d& p) {
  return cv::Point(static_cast<int>(std::lround(c.fx * p.x() / p.z() + c.cx)),
                   static_cast<int>(std::lround(c.fy * p.y() / p.z() + c.cy)));
}

Eigen::Vector3d ray(const Camera& c, cv::Point px) {
  return Eigen::Vector3d((px.x - c.cx) / c.fx, (px.y - c.cy) / c.fy, 1.0);
}

HandShape fist_shape() {
  HandShape s;
  for (int f = kIndex; f < kFingerCount; ++f) s.flex[f] = {90, 100, 65};
  return s;  // the thumb stays out beside the index, clear of the fingers
}

// Every buffer pixel consistent with `part`: depth finite, normal unit.
void expect_consistent(const HandBuffers& b) {
  int bad = 0;
  for (int v = 0; v < b.part.rows; ++v)
    for (int u = 0; u < b.part.cols; ++u) {
      const bool on = b.part(v, u) != 0;
      const float z = b.depth(v, u);
      const double n = cv::norm(b.normal(v, u));
      if (on != std::isfinite(z) || (on && std::fabs(n - 1.0) > 1e-3) || (!on && n != 0.0) ||
          b.part(v, u) > 2)
        ++bad;
    }
  EXPECT_EQ(bad, 0);
}

bool same(const HandBuffers& a, const HandBuffers& b) {
  if (a.part.size() != b.part.size() || a.box != b.box) return false;
  cv::Mat1b neq;
  cv::compare(a.depth, b.depth, neq, cv::CMP_NE);  // inf == inf
  if (cv::countNonZero(neq) != 0 || cv::countNonZero(a.part != b.part) != 0) return false;
  cv::Mat diff;
  cv::absdiff(a.normal, b.normal, diff);
  return cv::norm(diff, cv::NORM_INF) == 0.0;
}

TEST(HandRenderTest, CurledFingersHideThePalm) {
  const Camera cam;
  HandPose pose;  // palm to the camera, fingers curled towards it
  pose.shape = fist_shape();
  pose.wrist_position = Eigen::Vector3d(0.0, 0.05, 0.5);
  const HandSkeleton s = forward_kinematics(adult_hand(), pose);
  HandBuffers b;
  render_hand(adult_hand(), pose, cam, &b);
  // The ring finger's PIP joint sits in front of the palm; the palm's front
  // face is the plane z = 0.5 - thickness / 2 here.
  const Eigen::Vector3d pip = s.joints[kRing][1];
  const double palm_front = 0.5 - 0.5 * adult_hand().palm_thickness;
  ASSERT_LT(pip.z(), palm_front - 0.02);
  const cv::Point px = project(cam, pip);
  ASSERT_EQ(b.part(px), 1);
  EXPECT_LT(b.depth(px), pip.z());          // the finger's near surface ...
  EXPECT_GT(b.depth(px), pip.z() - 0.02);   // ... not something far in front
  EXPECT_LT(b.depth(px), palm_front - 0.02);  // so the palm behind is hidden
  EXPECT_LT(b.normal(px)[2], 0.0f);          // facing the camera
}

TEST(HandRenderTest, PalmHidesFingersBentAwayBehindIt) {
  const Camera cam;
  HandPose pose;
  pose.wrist.roll = 180;  // back of the hand to the camera ...
  for (int f = kIndex; f < kFingerCount; ++f) pose.shape.flex[f] = {90, 0, 0};  // ... fingers bent away
  pose.wrist_position = Eigen::Vector3d(0.0, 0.05, 0.5);
  const HandSkeleton s = forward_kinematics(adult_hand(), pose);
  HandBuffers b;
  render_hand(adult_hand(), pose, cam, &b);
  for (int f = kIndex; f <= kRing; ++f) {
    const Eigen::Vector3d tip = s.joints[f][3];
    ASSERT_GT(tip.z(), 0.58) << f;  // straight back, 9 cm behind the palm
    const cv::Point px = project(cam, tip);
    ASSERT_EQ(b.part(px), 1) << f;
    // What is seen there is the back of the hand, not the fingertip.
    EXPECT_LT(b.depth(px), 0.5) << f;
    EXPECT_GT(b.depth(px), 0.5 - 0.5 * adult_hand().palm_thickness - 1e-4) << f;
  }
}

TEST(HandRenderTest, PalmDepthAndNormalAreExactThroughThePinhole) {
  const Camera cam;
  HandPose pose;
  pose.wrist = WristPose{30, 20, 15};  // tilted: depth varies across the palm
  pose.wrist_position = Eigen::Vector3d(0.12, 0.08, 0.45);
  const HandSkeleton s = forward_kinematics(adult_hand(), pose);
  HandBuffers b;
  render_hand(adult_hand(), pose, cam, &b);
  const Eigen::Vector3d n = s.palm_normal;
  ASSERT_LT(n.z(), 0.0);  // the palm faces the camera
  // The palm's near face: (p - wrist) . n = thickness / 2.
  const double r = 0.5 * adult_hand().palm_thickness;
  for (const Eigen::Vector3d& hand_point : {Eigen::Vector3d(-0.005, 0.055, 0.0), Eigen::Vector3d(-0.015, 0.07, 0.0)}) {
    const cv::Point px = project(cam, s.rotation * hand_point + s.wrist);
    const Eigen::Vector3d d = ray(cam, px);
    const double t = (s.wrist.dot(n) + r) / d.dot(n);
    ASSERT_EQ(b.part(px), 1);
    EXPECT_NEAR(b.depth(px), t, 2e-5);  // camera z, not distance along the ray
    EXPECT_NEAR(b.normal(px)[0], n.x(), 1e-5);
    EXPECT_NEAR(b.normal(px)[1], n.y(), 1e-5);
    EXPECT_NEAR(b.normal(px)[2], n.z(), 1e-5);
  }
}

TEST(HandRenderTest, FingertipDepthIsTheSpheresNearSide) {
  const Camera cam;
  HandPose pose;
  pose.wrist.pitch = 90;  // a flat hand, fingers pointing at the camera
  pose.wrist_position = Eigen::Vector3d(-0.08, 0.04, 0.6);
  const HandGeometry g = adult_hand();
  const HandSkeleton s = forward_kinematics(g, pose);
  HandBuffers b;
  render_hand(g, pose, cam, &b);
  const Eigen::Vector3d c = s.joints[kMiddle][3];
  const double radius = 0.86 * g.finger_radius[kMiddle];  // the distal taper
  const cv::Point px = project(cam, c);
  const Eigen::Vector3d d = ray(cam, px);
  const double dd = d.squaredNorm(), pd = d.dot(c);
  const double t = (pd - std::sqrt(pd * pd - dd * (c.squaredNorm() - radius * radius))) / dd;
  ASSERT_EQ(b.part(px), 1);
  EXPECT_NEAR(b.depth(px), t, 2e-5);
  const Eigen::Vector3d normal = (t * d - c).normalized();
  EXPECT_NEAR(b.normal(px)[2], normal.z(), 1e-4);
}

TEST(HandRenderTest, SleeveIsItsOwnPartBelowTheGlove) {
  const Camera cam;
  HandPose pose;
  pose.wrist_position = Eigen::Vector3d(0.0, -0.05, 0.5);
  HandBuffers b;
  render_hand(adult_hand(), pose, cam, &b);
  // 10 cm down the forearm from the wrist.
  const cv::Point px = project(cam, pose.wrist_position + Eigen::Vector3d(0.0, 0.10, 0.0));
  EXPECT_EQ(b.part(px), 2);
  EXPECT_FALSE(b.box.contains(px));
  EXPECT_EQ(b.part(project(cam, pose.wrist_position + Eigen::Vector3d(0.0, -0.05, 0.0))), 1);
}

TEST(HandRenderTest, BoxIsExactlyTheGloveAndDrawnCoversEverything) {
  const Camera cam;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  HandBuffers b;
  for (int i = 0; i < static_cast<int>(gesture_table().size()); i += 3) {
    HandPose pose = canonical_pose(i, cam);
    pose.wrist.roll += 20 * unit(rng);
    pose.wrist.pitch += 20 * unit(rng);
    pose.wrist.yaw += 25 * unit(rng);
    pose.wrist_position += Eigen::Vector3d(0.05 * unit(rng), 0.05 * unit(rng), 0.15 * unit(rng));
    render_hand(adult_hand(), pose, cam, &b);
    cv::Mat1b glove, any;
    cv::compare(b.part, 1, glove, cv::CMP_EQ);
    cv::compare(b.part, 0, any, cv::CMP_NE);
    EXPECT_EQ(b.box, cv::boundingRect(glove)) << gesture_table()[i].name;
    const cv::Rect all = cv::boundingRect(any);
    EXPECT_EQ(all & b.drawn, all) << gesture_table()[i].name;
    expect_consistent(b);
  }
}

TEST(HandRenderTest, SecondCallLeavesNoStalePixels) {
  const Camera cam;
  HandPose big = canonical_pose(*gesture_index("spread"), cam);
  big.wrist_position.z() = 0.3;  // large and near
  HandPose small = canonical_pose(*gesture_index("fist"), cam);
  small.wrist_position += Eigen::Vector3d(0.1, -0.05, 0.4);  // small and off to one side
  HandBuffers reused, fresh;
  render_hand(adult_hand(), big, cam, &reused);
  const void* depth_data = reused.depth.data;
  const void* normal_data = reused.normal.data;
  render_hand(adult_hand(), small, cam, &reused);
  render_hand(adult_hand(), small, cam, &fresh);
  EXPECT_TRUE(same(reused, fresh));
  EXPECT_EQ(reused.depth.data, depth_data);  // not reallocated
  EXPECT_EQ(reused.normal.data, normal_data);
}

TEST(HandRenderTest, SizesFollowTheCamera) {
  HandBuffers b;
  const HandPose pose = canonical_pose(*gesture_index("palm"), Camera());
  const Camera small = Camera().scaled(320, 240), large = Camera().scaled(1280, 960);
  render_hand(adult_hand(), pose, small, &b);
  ASSERT_EQ(b.depth.size(), cv::Size(320, 240));
  ASSERT_EQ(b.normal.size(), cv::Size(320, 240));
  ASSERT_EQ(b.part.size(), cv::Size(320, 240));
  const cv::Rect a = b.box;
  render_hand(adult_hand(), pose, large, &b);
  ASSERT_EQ(b.part.size(), cv::Size(1280, 960));
  EXPECT_NEAR(b.box.height, 4 * a.height, 4);
  EXPECT_NEAR(b.box.width, 4 * a.width, 4);
  expect_consistent(b);
  // Back down: reallocated to the small size, same result as the first time.
  HandBuffers fresh;
  render_hand(adult_hand(), pose, small, &b);
  render_hand(adult_hand(), pose, small, &fresh);
  EXPECT_TRUE(same(b, fresh));
}

TEST(HandRenderTest, SilhouetteShrinksWithDistance) {
  const Camera cam;
  HandBuffers b;
  HandPose pose = canonical_pose(*gesture_index("palm"), cam);
  pose.wrist_position = Eigen::Vector3d(0.0, 0.085, 0.4);  // the whole hand in view
  render_hand(adult_hand(), pose, cam, &b);
  const int near_height = b.box.height;
  pose.wrist_position *= 2.0;  // twice as far along the same line of sight
  render_hand(adult_hand(), pose, cam, &b);
  EXPECT_NEAR(static_cast<double>(near_height) / b.box.height, 2.0, 0.05);
}

TEST(HandRenderTest, IsDeterministic) {
  const Camera cam;
  for (const char* name : {"ok", "claw", "tulip"}) {
    HandBuffers a, b;
    const HandPose pose = canonical_pose(*gesture_index(name), cam);
    render_hand(adult_hand(), pose, cam, &a);
    render_hand(adult_hand(), pose, cam, &b);
    EXPECT_TRUE(same(a, b)) << name;
  }
}

TEST(HandRenderTest, HandOutOfViewDrawsNothingAndEdgesClip) {
  const Camera cam;
  HandBuffers b;
  HandPose pose;
  pose.wrist_position = Eigen::Vector3d(0.0, 0.0, -0.5);  // behind the camera
  render_hand(adult_hand(), pose, cam, &b);
  EXPECT_TRUE(b.box.empty());
  EXPECT_TRUE(b.drawn.empty());
  EXPECT_EQ(cv::countNonZero(b.part), 0);
  pose.wrist_position = Eigen::Vector3d(0.25, 0.0, 0.4);  // half out on the right
  render_hand(adult_hand(), pose, cam, &b);
  ASSERT_FALSE(b.box.empty());
  EXPECT_EQ(b.box.br().x, cam.width);
  expect_consistent(b);
  pose.wrist_position = Eigen::Vector3d(0.0, 0.05, 0.05);  // the hand reaches the lens
  render_hand(adult_hand(), pose, cam, &b);
  expect_consistent(b);
}

TEST(HandRenderTest, CanonicalMaskIsTheCentredGlove) {
  const Camera cam;
  const cv::Mat1b m = canonical_mask(*gesture_index("palm"), cam);
  ASSERT_EQ(m.size(), cv::Size(cam.width, cam.height));
  const cv::Rect box = cv::boundingRect(m);
  EXPECT_NEAR(box.x + 0.5 * (box.width - 1), cam.cx, 1.0);
  EXPECT_NEAR(box.y + 0.5 * (box.height - 1), cam.cy, 1.0);
  double lo, hi;
  cv::minMaxLoc(m, &lo, &hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 255.0);
  EXPECT_EQ(cv::countNonZero(canonical_mask(-1, cam)), 0);
  EXPECT_EQ(cv::countNonZero(canonical_mask(50, cam)), 0);
}

}  // namespace
}  // namespace afeis::synth
