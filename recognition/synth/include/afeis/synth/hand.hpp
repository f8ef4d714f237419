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
// positive away from the middle finger. For the thumb, flex = {CMC, MCP, IP}
// and thumb_opposition rotates its base across the palm (0: beside the index
// in the palm plane, 90: opposing the palm).
struct HandShape {
  std::array<std::array<double, 3>, kFingerCount> flex{};
  std::array<double, kFingerCount> spread{};
  double thumb_opposition = 0.0;
};

// Wrist orientation of a gesture relative to the canonical view (palm facing
// the camera, fingers up) [deg]: roll about the hand's +y (fingers' axis),
// pitch about +x, yaw about the camera's view axis (in-plane).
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

// Where and how the hand is seen: a shape (possibly between two gestures),
// its orientation and the wrist position in the camera frame.
struct HandPose {
  HandShape shape;
  WristPose wrist;
  Eigen::Vector3d wrist_position{0.0, 0.05, 0.6};  // camera frame [m]
};

// Linear blend of two shapes, t in [0, 1] (0: a, 1: b): the transient hands
// between gestures.
HandShape blend(const HandShape& a, const HandShape& b, double t);
WristPose blend(const WristPose& a, const WristPose& b, double t);

}  // namespace afeis::synth
