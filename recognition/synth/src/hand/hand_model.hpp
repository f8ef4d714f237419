// The hand as solid primitives, shared by the kinematics (hand.cpp) and the
// rasterizer (hand_render.cpp): capsules for the phalanges and the forearm,
// rounded slabs (a flat convex quad swept by a sphere) for the palm and the
// wrist. Internal to afeis_hand.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "afeis/synth/hand.hpp"

namespace afeis::synth::detail {

inline constexpr std::uint8_t kPartGlove = 1;
inline constexpr std::uint8_t kPartSleeve = 2;

// The points of the hand that do not move with the fingers, in the hand
// frame [m].
struct HandLayout {
  std::array<Eigen::Vector3d, kFingerCount> base;  // MCP joints; the thumb's CMC
  std::array<Eigen::Vector3d, 4> palm;             // palm quad, counter-clockwise about +z
  double palm_radius = 0.0;                        // half the palm's thickness
  std::array<Eigen::Vector3d, 4> wrist;            // the glove's cuff quad
  double wrist_radius = 0.0;
  Eigen::Vector3d web;                             // the thenar web's corner on the palm
  double thenar_radius = 0.0;
  Eigen::Vector3d forearm_a, forearm_b;            // sleeve axis, wrist end first
  double forearm_radius = 0.0;
};
HandLayout hand_layout(const HandGeometry& geometry);

// The radius of segment `segment` (0 proximal .. 2 distal) of finger `f`:
// tapering from finger_radius[f]; the thumb's metacarpal is thicker (the
// thenar eminence).
double segment_radius(const HandGeometry& geometry, int f, int segment);

// The joints of every finger in the hand frame (see HandSkeleton::joints).
std::array<std::array<Eigen::Vector3d, 4>, kFingerCount> hand_frame_joints(
    const HandGeometry& geometry, const HandLayout& layout, const HandShape& shape);

struct Capsule {
  Eigen::Vector3f a, b;  // camera frame [m]
  float r = 0.0f;
  std::uint8_t part = 0;
};
struct Slab {
  std::array<Eigen::Vector3f, 4> corner;  // planar convex polygon, camera frame [m]
  int count = 4;                          // corners used: 3 or 4
  float r = 0.0f;
  std::uint8_t part = 0;
};
inline constexpr int kCapsuleCount = 3 * kFingerCount + 1;  // phalanges, forearm
inline constexpr int kSlabCount = 3;                        // palm, wrist, thenar
struct HandPrimitives {
  std::array<Capsule, kCapsuleCount> capsule;  // the forearm (sleeve) first
  std::array<Slab, kSlabCount> slab;
};
// The posed hand's primitives in the camera frame.
void hand_primitives(const HandGeometry& geometry, const HandPose& pose, HandPrimitives* out);

}  // namespace afeis::synth::detail
