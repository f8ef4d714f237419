// The kinematic hand: proportions, frame conventions, forward kinematics.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "afeis/synth/hand.hpp"

namespace afeis::synth {
namespace {

constexpr double kTol = 1e-9;

HandShape random_shape(std::mt19937* rng) {
  std::uniform_real_distribution<double> angle(-120.0, 120.0);
  HandShape s;
  for (auto& f : s.flex)
    for (double& j : f) j = angle(*rng);
  for (double& sp : s.spread) sp = angle(*rng) / 3.0;
  s.thumb_opposition = angle(*rng);
  return s;
}

WristPose random_wrist(std::mt19937* rng) {
  std::uniform_real_distribution<double> angle(-180.0, 180.0);
  return WristPose{angle(*rng), angle(*rng), angle(*rng)};
}

TEST(HandTest, AdultHandHasAdultProportions) {
  const HandGeometry g = adult_hand();
  // Hand length, wrist centre to the middle fingertip: 0.17-0.21 m for adults.
  double middle = 0.0;
  for (double l : g.segment_length[kMiddle]) middle += l;
  const double hand_length = g.palm_length + middle + 0.86 * g.finger_radius[kMiddle];
  EXPECT_GT(hand_length, 0.17);
  EXPECT_LT(hand_length, 0.21);
  EXPECT_GT(g.palm_width, 0.075);
  EXPECT_LT(g.palm_width, 0.095);
  auto total = [&](int f) { return g.segment_length[f][0] + g.segment_length[f][1] + g.segment_length[f][2]; };
  // Middle longest, little shortest; phalanges shorten towards the tip.
  EXPECT_GT(total(kMiddle), total(kRing));
  EXPECT_GT(total(kRing), total(kIndex));
  EXPECT_GT(total(kIndex), total(kLittle));
  for (int f = kIndex; f < kFingerCount; ++f) {
    EXPECT_GT(g.segment_length[f][0], g.segment_length[f][1]) << f;
    EXPECT_GT(g.segment_length[f][1], g.segment_length[f][2]) << f;
    EXPECT_GT(g.finger_radius[f], 0.007) << f;
    EXPECT_LT(g.finger_radius[f], 0.013) << f;
  }
  EXPECT_GT(g.finger_radius[kThumb], g.finger_radius[kLittle]);
}

TEST(HandTest, ScaledHandScalesLengthsAndGirths) {
  const HandGeometry a = adult_hand();
  const HandGeometry b = scaled_hand(a, 1.1, 0.9);
  EXPECT_NEAR(b.palm_length, 1.1 * a.palm_length, kTol);
  EXPECT_NEAR(b.segment_length[kIndex][1], 1.1 * a.segment_length[kIndex][1], kTol);
  EXPECT_NEAR(b.palm_width, 0.9 * a.palm_width, kTol);
  EXPECT_NEAR(b.finger_radius[kThumb], 0.9 * a.finger_radius[kThumb], kTol);
  const HandGeometry c = scaled_hand(a, 0.0, -1.0);  // nonsense scales mean 1
  EXPECT_EQ(c.palm_length, a.palm_length);
  EXPECT_EQ(c.palm_width, a.palm_width);
}

TEST(HandTest, BoneLengthsArePreservedUnderAnyPose) {
  const HandGeometry g = adult_hand();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    HandPose pose;
    pose.shape = random_shape(&rng);
    pose.wrist = random_wrist(&rng);
    pose.wrist_position = Eigen::Vector3d(0.1, -0.2, 0.7);
    const HandSkeleton s = forward_kinematics(g, pose);
    for (int f = 0; f < kFingerCount; ++f)
      for (int j = 0; j < 3; ++j)
        ASSERT_NEAR((s.joints[f][j + 1] - s.joints[f][j]).norm(), g.segment_length[f][j], 1e-12)
            << "finger " << f << " segment " << j << " trial " << trial;
    // The base joints are rigid with the palm: their distance to the wrist
    // does not depend on the pose.
    const HandSkeleton rest = forward_kinematics(g, HandPose{});
    for (int f = 0; f < kFingerCount; ++f)
      ASSERT_NEAR((s.joints[f][0] - s.wrist).norm(), (rest.joints[f][0] - rest.wrist).norm(), 1e-12);
  }
}

TEST(HandTest, FlatHandFingertipsLieInThePalmPlane) {
  const HandGeometry g = adult_hand();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    HandPose pose;  // all angles 0: a flat hand
    pose.wrist = random_wrist(&rng);
    std::uniform_real_distribution<double> spread(-20.0, 20.0);
    for (int f = kIndex; f < kFingerCount; ++f) pose.shape.spread[f] = spread(rng);
    pose.wrist_position = Eigen::Vector3d(-0.05, 0.02, 0.5);
    const HandSkeleton s = forward_kinematics(g, pose);
    EXPECT_NEAR(s.palm_normal.norm(), 1.0, kTol);
    for (int f = kIndex; f < kFingerCount; ++f)
      for (int j = 0; j < 4; ++j)
        EXPECT_NEAR((s.joints[f][j] - s.wrist).dot(s.palm_normal), 0.0, 1e-12) << f << " " << j;
    // The thumb at opposition 0 and no flexion lies in a plane parallel to
    // the palm's, through its CMC joint (4 mm palmar of the mid-plane).
    const double cmc = (s.joints[kThumb][0] - s.wrist).dot(s.palm_normal);
    EXPECT_GT(cmc, 0.0);
    EXPECT_NEAR((s.joints[kThumb][3] - s.wrist).dot(s.palm_normal), cmc, 1e-12);
  }
}

TEST(HandTest, CanonicalViewFollowsTheFrameConventions) {
  // Palm to the camera, fingers up: hand +x is image right (the thumb side
  // of a right palm), +y is image up (camera -y), +z comes to the camera.
  const Eigen::Matrix3d r = wrist_rotation(WristPose{});
  EXPECT_TRUE(r.isApprox(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()));
  EXPECT_NEAR(r.determinant(), 1.0, kTol);
  const HandSkeleton s = forward_kinematics(adult_hand(), HandPose{});
  EXPECT_GT(s.joints[kThumb][3].x(), s.joints[kLittle][3].x());  // thumb on the right
  EXPECT_LT(s.joints[kMiddle][3].y(), s.wrist.y());               // fingers up in the image
  EXPECT_NEAR(s.palm_normal.z(), -1.0, kTol);                     // palm faces the camera
}

TEST(HandTest, WristAnglesTurnTheHandAsDocumented) {
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  // roll 180: the back of the hand to the camera.
  EXPECT_TRUE((wrist_rotation({180, 0, 0}) * z).isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));
  // roll +90: the palm turns towards the thumb side (image right).
  EXPECT_TRUE((wrist_rotation({90, 0, 0}) * z).isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  // pitch +90: the fingers point at the camera.
  EXPECT_TRUE((wrist_rotation({0, 90, 0}) * y).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
  // yaw +90: clockwise in the image, fingers from up to right.
  EXPECT_TRUE((wrist_rotation({0, 0, 90}) * y).isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  // yaw is about the view axis after roll and pitch: the palm normal keeps its z.
  const Eigen::Vector3d n = wrist_rotation({30, 20, 0}) * z, m = wrist_rotation({30, 20, 70}) * z;
  EXPECT_NEAR(n.z(), m.z(), 1e-12);
}

TEST(HandTest, KnownAnglesGiveKnownPositions) {
  const HandGeometry g = adult_hand();
  HandPose pose;
  pose.wrist_position = Eigen::Vector3d(0.0, 0.0, 0.5);
  const HandSkeleton flat = forward_kinematics(g, pose);
  const Eigen::Vector3d mcp = flat.joints[kMiddle][0];
  // The middle finger's MCP is on the hand's y axis, palm_length from the wrist.
  EXPECT_TRUE(mcp.isApprox(Eigen::Vector3d(0.0, -g.palm_length, 0.5), 1e-12));
  const double l0 = g.segment_length[kMiddle][0], l1 = g.segment_length[kMiddle][1],
               l2 = g.segment_length[kMiddle][2];
  EXPECT_TRUE(flat.joints[kMiddle][3].isApprox(mcp - Eigen::Vector3d(0, l0 + l1 + l2, 0), 1e-12));

  // MCP 90: the straight finger points out of the palm, at the camera.
  pose.shape.flex[kMiddle] = {90, 0, 0};
  const HandSkeleton bent = forward_kinematics(g, pose);
  EXPECT_TRUE(bent.joints[kMiddle][3].isApprox(mcp - Eigen::Vector3d(0, 0, l0 + l1 + l2), 1e-12));

  // MCP 90, PIP 90: the middle phalanx turns back down, parallel to the palm.
  pose.shape.flex[kMiddle] = {90, 90, 0};
  const HandSkeleton hook = forward_kinematics(g, pose);
  EXPECT_TRUE(hook.joints[kMiddle][3].isApprox(mcp + Eigen::Vector3d(0, l1 + l2, -l0), 1e-12));

  // Spread 30 on the index turns it 30 degrees towards the thumb side.
  pose.shape = HandShape{};
  pose.shape.spread[kIndex] = 30;
  const HandSkeleton spread = forward_kinematics(g, pose);
  const Eigen::Vector3d d = (spread.joints[kIndex][1] - spread.joints[kIndex][0]).normalized();
  EXPECT_TRUE(d.isApprox(Eigen::Vector3d(std::sin(M_PI / 6), -std::cos(M_PI / 6), 0), 1e-12));

  // The thumb: at rest it leaves the CMC kThumbRestAbduction off the
  // fingers' axis in the palm plane; opposition 90 lifts it out of the palm.
  pose.shape = HandShape{};
  const double a = kThumbRestAbduction * M_PI / 180.0;
  const HandSkeleton rest = forward_kinematics(g, pose);
  EXPECT_TRUE((rest.joints[kThumb][1] - rest.joints[kThumb][0])
                  .normalized()
                  .isApprox(Eigen::Vector3d(std::sin(a), -std::cos(a), 0), 1e-12));
  pose.shape.thumb_opposition = 90;
  const HandSkeleton opposed = forward_kinematics(g, pose);
  EXPECT_TRUE((opposed.joints[kThumb][1] - opposed.joints[kThumb][0])
                  .normalized()
                  .isApprox(Eigen::Vector3d(0, -std::cos(a), -std::sin(a)), 1e-12));
  // Opposed, the thumb's MCP and IP flex it back towards the palm (+z, away
  // from the camera here).
  pose.shape.flex[kThumb] = {0, 60, 60};
  const HandSkeleton curled = forward_kinematics(g, pose);
  EXPECT_GT(curled.joints[kThumb][3].z(), opposed.joints[kThumb][3].z());
}

TEST(HandTest, AnatomicalLimitsAreChecked) {
  HandShape s;
  EXPECT_TRUE(within_anatomical_limits(s));
  s.flex[kIndex][1] = 130;  // PIP beyond 110
  EXPECT_FALSE(within_anatomical_limits(s));
  s = HandShape{};
  s.thumb_opposition = -10;
  EXPECT_FALSE(within_anatomical_limits(s));
  s = HandShape{};
  s.spread[kLittle] = 40;
  EXPECT_FALSE(within_anatomical_limits(s));
}

}  // namespace
}  // namespace afeis::synth
