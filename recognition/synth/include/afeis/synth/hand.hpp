// The kinematic hand of the synthetic diver: a right hand in a glove, with
// palm, wrist and forearm, four fingers of three joints and a thumb with a
// base rotation of its own. Units: lengths [m], angles [deg].
//
// Frames. The hand frame has its origin at the wrist centre, +y along the
// middle finger (wrist → fingertips), +x towards the thumb side of a right
// hand seen palm-first, +z out of the palm. The camera frame is OpenCV's:
// +x right, +y down, +z forward (into the scene). A HandPose places the hand
// frame in the camera frame.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace afeis::synth {

enum Finger { kThumb = 0, kIndex = 1, kMiddle = 2, kRing = 3, kLittle = 4 };
inline constexpr int kFingerCount = 5;

// One hand shape: joint angles [deg]. For fingers, flex[f] = {MCP, PIP, DIP},
// 0 straight, positive towards the palm; spread[f] is abduction at the MCP,
// positive away from the middle finger (for the middle finger itself:
// positive towards the index). For the thumb, flex = {CMC, MCP, IP} and
// thumb_opposition rotates its base across the palm (0: beside the index in
// the palm plane, 90: opposing the palm). Kinematics, in the hand frame:
//  - a finger's joints rotate about its own axis in the palm plane (the hand
//    x axis turned by the spread), so a finger moves in one plane;
//  - the thumb's metacarpal starts at its CMC joint pointing along
//    Rz(cmc) * Ry(-opposition) * Rz(-(kThumbRestAbduction + spread)) * y:
//    spread opens it away from the index in the palm plane, opposition lifts
//    it out of the palm plane about the hand's y axis, CMC flexion sweeps it
//    about the palm normal across the palm (towards the little finger); MCP
//    and IP then flex it in its own plane, the tip curling towards the palm.
struct HandShape {
  std::array<std::array<double, 3>, kFingerCount> flex{};
  std::array<double, kFingerCount> spread{};
  double thumb_opposition = 0.0;
};

// The thumb's abduction from the fingers' axis at spread 0 [deg].
inline constexpr double kThumbRestAbduction = 30.0;

// Anatomical joint ranges [deg] (a gloved adult hand, active motion); the
// gesture table stays inside them. Finger MCP hyperextends a little, PIP
// hardly; negative spread brings a finger towards (and, for crossed
// fingers, over) the middle finger.
struct JointRange {
  double lo, hi;
};
inline constexpr JointRange kFingerFlexRange[3] = {{-20.0, 95.0}, {-5.0, 110.0}, {-10.0, 90.0}};
inline constexpr JointRange kFingerSpreadRange = {-25.0, 30.0};
inline constexpr JointRange kThumbFlexRange[3] = {{-15.0, 60.0}, {-10.0, 80.0}, {-20.0, 90.0}};
inline constexpr JointRange kThumbSpreadRange = {-30.0, 60.0};
inline constexpr JointRange kThumbOppositionRange = {0.0, 90.0};
// True when every angle of `shape` is inside the ranges above.
bool within_anatomical_limits(const HandShape& shape);

// Wrist orientation of a gesture relative to the canonical view (palm facing
// the camera, fingers up) [deg]: roll about the hand's +y (fingers' axis),
// pitch about +x, yaw about the camera's view axis (in-plane). Applied in
// that order to the hand in the canonical view, about fixed axes (roll about
// the image's vertical, pitch about its horizontal, yaw about the view axis):
// R(camera <- hand) = Rz(yaw) * C * Rx(pitch) * Ry(roll), C = diag(1, -1, -1)
// the canonical view. Positive roll turns the palm towards the thumb side
// (the little-finger edge comes to the camera); positive pitch tips the
// fingertips towards the camera; positive yaw turns the hand clockwise in
// the image (+x right, +y down).
struct WristPose {
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;
};

// One of the 50 static gestures: a hand shape and a wrist orientation.
struct GestureDef {
  std::string name;         // as in keymaps/vocabulary.txt
  HandShape shape;
  WristPose wrist;
  std::string description;  // one line, for docs/gestures.md
};

// The 50 gestures, in the order of keymaps/vocabulary.txt (that order is the
// class index of the recognizer).
const std::vector<GestureDef>& gesture_table();
// The index of gesture `name` in gesture_table(), or nullopt.
std::optional<int> gesture_index(std::string_view name);

// Sizes of one diver's hand [m]. adult_hand() is a median adult's.
struct HandGeometry {
  double palm_width = 0.085, palm_length = 0.095, palm_thickness = 0.028;
  std::array<std::array<double, 3>, kFingerCount> segment_length{};  // proximal → distal
  std::array<double, kFingerCount> finger_radius{};                  // at the base; tapers
  double forearm_length = 0.25, forearm_radius = 0.03;
};
HandGeometry adult_hand();
// Another diver: `hand` with its lengths times `length_scale` and its widths,
// thicknesses and radii times `girth_scale` (both about 0.85 to 1.15 for
// adults; values <= 0 are taken as 1).
HandGeometry scaled_hand(const HandGeometry& hand, double length_scale, double girth_scale);

// Where and how the hand is seen: a shape (possibly between two gestures),
// its orientation and the wrist position in the camera frame.
struct HandPose {
  HandShape shape;
  WristPose wrist;
  Eigen::Vector3d wrist_position{0.0, 0.05, 0.6};  // camera frame [m]
};

// The rotation of the hand frame into the camera frame for `wrist` (see
// WristPose for the order and signs).
Eigen::Matrix3d wrist_rotation(const WristPose& wrist);

// The posed skeleton in the camera frame [m]. joints[f] = base joint (MCP;
// the thumb's CMC), the next two joints (PIP, DIP; the thumb's MCP, IP) and
// the tip (the centre of the distal segment's end; the surface is one
// radius further). palm_normal points out of the palm.
struct HandSkeleton {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // camera <- hand
  Eigen::Vector3d wrist = Eigen::Vector3d::Zero();
  std::array<std::array<Eigen::Vector3d, 4>, kFingerCount> joints{};
  Eigen::Vector3d palm_normal = Eigen::Vector3d::UnitZ();
};
// Forward kinematics of `pose` for a hand of `geometry`. Any angles are
// accepted (no clamping); the segment lengths are kept exactly.
HandSkeleton forward_kinematics(const HandGeometry& geometry, const HandPose& pose);

// Linear blend of two shapes, t in [0, 1] (0: a, 1: b): the transient hands
// between gestures.
HandShape blend(const HandShape& a, const HandShape& b, double t);
WristPose blend(const WristPose& a, const WristPose& b, double t);

}  // namespace afeis::synth
