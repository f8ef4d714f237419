// The kinematic hand: an adult's proportions, the layout of palm, wrist and
// forearm, forward kinematics from joint angles to joint positions, and the
// solid primitives the rasterizer draws.
#include <cmath>

#include "afeis/synth/hand.hpp"
#include "hand_model.hpp"

namespace afeis::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;
double rad(double deg) { return deg * kPi / 180.0; }

Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double deg) {
  return Eigen::AngleAxisd(rad(deg), axis.normalized()).toRotationMatrix();
}

// Reference proportions the layout fractions below were measured against.
constexpr double kRefWidth = 0.084, kRefLength = 0.094, kRefThickness = 0.028;

bool in(double v, JointRange r) { return v >= r.lo && v <= r.hi; }

}  // namespace

HandGeometry adult_hand() {
  // A median adult's hand in a thin glove (about 1.5 mm added to each radius).
  // Lengths are joint centre to joint centre; the distal one ends at the
  // centre of the fingertip's round, one radius short of the tip. Phalanx
  // ratios follow Buchholz et al., "Anthropometric data for describing the
  // kinematics of the human hand" (Ergonomics 35, 1992), for a hand of
  // length 0.19 m (wrist crease to middle fingertip).
  HandGeometry g;
  g.palm_width = kRefWidth;         // across the MCP heads, index to little
  g.palm_length = kRefLength;       // wrist centre to the middle finger's MCP
  g.palm_thickness = kRefThickness;
  g.segment_length[kThumb] = {0.046, 0.032, 0.022};  // metacarpal, proximal, distal
  g.segment_length[kIndex] = {0.041, 0.024, 0.017};
  g.segment_length[kMiddle] = {0.046, 0.028, 0.018};
  g.segment_length[kRing] = {0.043, 0.027, 0.017};
  g.segment_length[kLittle] = {0.034, 0.020, 0.016};
  g.finger_radius = {0.0112, 0.0110, 0.0112, 0.0106, 0.0094};
  g.forearm_length = 0.25;
  g.forearm_radius = 0.032;  // the suit's sleeve over the forearm
  return g;
}

HandGeometry scaled_hand(const HandGeometry& hand, double length_scale, double girth_scale) {
  const double ls = length_scale > 0.0 ? length_scale : 1.0;
  const double gs = girth_scale > 0.0 ? girth_scale : 1.0;
  HandGeometry g = hand;
  g.palm_width *= gs;
  g.palm_thickness *= gs;
  g.palm_length *= ls;
  for (int f = 0; f < kFingerCount; ++f) {
    for (double& l : g.segment_length[f]) l *= ls;
    g.finger_radius[f] *= gs;
  }
  g.forearm_length *= ls;
  g.forearm_radius *= gs;
  return g;
}

bool within_anatomical_limits(const HandShape& s) {
  for (int f = kIndex; f < kFingerCount; ++f) {
    for (int j = 0; j < 3; ++j)
      if (!in(s.flex[f][j], kFingerFlexRange[j])) return false;
    if (!in(s.spread[f], kFingerSpreadRange)) return false;
  }
  for (int j = 0; j < 3; ++j)
    if (!in(s.flex[kThumb][j], kThumbFlexRange[j])) return false;
  return in(s.spread[kThumb], kThumbSpreadRange) &&
         in(s.thumb_opposition, kThumbOppositionRange);
}

Eigen::Matrix3d wrist_rotation(const WristPose& w) {
  const Eigen::Matrix3d canonical = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  return rot(Eigen::Vector3d::UnitZ(), w.yaw) * canonical * rot(Eigen::Vector3d::UnitX(), w.pitch) *
         rot(Eigen::Vector3d::UnitY(), w.roll);
}

namespace detail {

HandLayout hand_layout(const HandGeometry& g) {
  const double sw = g.palm_width / kRefWidth, sl = g.palm_length / kRefLength,
               st = g.palm_thickness / kRefThickness;
  const double r_index = g.finger_radius[kIndex], r_little = g.finger_radius[kLittle];
  HandLayout h;
  // MCP heads in a gentle arc, the middle finger's on the hand's y axis
  // (the third metacarpal lines up with the forearm), spaced so that the
  // outer edges of index and little finger span the palm's width.
  const double s = (g.palm_width - r_index - r_little) / 3.0;
  const double L = g.palm_length;
  h.base[kIndex] = {s, L - 0.004 * sl, 0.0};
  h.base[kMiddle] = {0.0, L, 0.0};
  h.base[kRing] = {-s, L - 0.006 * sl, 0.0};
  h.base[kLittle] = {-2.0 * s, L - 0.017 * sl, 0.0};
  // The thumb's CMC joint: low on the radial side, a little palmar.
  h.base[kThumb] = {0.016 * sw, 0.022 * sl, 0.004 * st};

  h.palm_radius = 0.5 * g.palm_thickness;
  const double pr = h.palm_radius;
  // Palm quad (its rounded rim adds pr all round): flush with the outer
  // edges of index and little finger at the knuckles, narrower at the wrist.
  h.palm[0] = {-2.0 * s - r_little + pr, h.base[kLittle].y(), 0.0};
  h.palm[1] = {-0.030 * sw, 0.024 * sl, 0.0};
  h.palm[2] = {0.017 * sw, 0.024 * sl, 0.0};
  h.palm[3] = {s + r_index - pr, h.base[kIndex].y(), 0.0};

  // The glove's cuff over the wrist: 58 mm by 32 mm, wider where it meets the palm.
  h.wrist_radius = 0.016 * st;
  h.wrist[0] = {-0.022 * sw, 0.024 * sl, 0.0};
  h.wrist[1] = {-0.016 * sw, -0.035 * sl, 0.0};
  h.wrist[2] = {0.010 * sw, -0.035 * sl, 0.0};
  h.wrist[3] = {0.012 * sw, 0.024 * sl, 0.0};

  // The thenar eminence and the web between thumb and index: a triangle
  // from the thumb's CMC and MCP joints to this point on the palm.
  h.web = {0.9 * s, 0.62 * L, 0.002 * st};
  h.thenar_radius = 0.011 * st;

  // The sleeve starts where the glove ends: its round end covers the cuff's
  // lower part, leaving about 20 mm of the cuff in sight.
  h.forearm_radius = g.forearm_radius;
  h.forearm_a = {-0.003 * sw, -0.035 * sl - 0.45 * g.forearm_radius, 0.0};
  h.forearm_b = h.forearm_a - Eigen::Vector3d(0.0, g.forearm_length, 0.0);
  return h;
}

double segment_radius(const HandGeometry& g, int f, int segment) {
  static constexpr double kFingerTaper[3] = {1.0, 0.93, 0.86};
  static constexpr double kThumbTaper[3] = {1.25, 1.0, 0.92};
  return g.finger_radius[f] * (f == kThumb ? kThumbTaper[segment] : kFingerTaper[segment]);
}

// Joints of every finger in the hand frame.
std::array<std::array<Eigen::Vector3d, 4>, kFingerCount> hand_frame_joints(
    const HandGeometry& g, const HandLayout& h, const HandShape& shape) {
  std::array<std::array<Eigen::Vector3d, 4>, kFingerCount> joints;
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                        z = Eigen::Vector3d::UnitZ();
  for (int f = 0; f < kFingerCount; ++f) {
    Eigen::Matrix3d base;  // the finger's frame: its axis is base * y, it bends about base * z
    Eigen::Vector3d axis;  // the joints' common rotation axis
    if (f == kThumb) {
      base = rot(z, shape.flex[f][0]) * rot(y, -shape.thumb_opposition) *
             rot(z, -(kThumbRestAbduction + shape.spread[f]));
      axis = base * z;
    } else {
      // Positive spread turns index (and middle) towards +x, ring and little towards -x.
      const double sign = (f == kIndex || f == kMiddle) ? -1.0 : 1.0;
      base = rot(z, sign * shape.spread[f]);
      axis = base * x;
    }
    Eigen::Vector3d dir = base * y;
    Eigen::Vector3d p = h.base[f];
    joints[f][0] = p;
    for (int j = 0; j < 3; ++j) {
      // The thumb's CMC angle is already in `base`; the fingers' MCP is the first bend.
      const bool bends_here = f != kThumb || j > 0;
      if (bends_here) dir = rot(axis, shape.flex[f][j]) * dir;
      p += g.segment_length[f][j] * dir;
      joints[f][j + 1] = p;
    }
  }
  return joints;
}

void hand_primitives(const HandGeometry& g, const HandPose& pose, HandPrimitives* out) {
  const HandLayout h = hand_layout(g);
  const Eigen::Matrix3d R = wrist_rotation(pose.wrist);
  const Eigen::Vector3d& t = pose.wrist_position;
  auto cam = [&](const Eigen::Vector3d& p) -> Eigen::Vector3f { return (R * p + t).cast<float>(); };

  Capsule& fore = out->capsule[0];
  fore.a = cam(h.forearm_a);
  fore.b = cam(h.forearm_b);
  fore.r = static_cast<float>(h.forearm_radius);
  fore.part = kPartSleeve;

  const auto joints = hand_frame_joints(g, h, pose.shape);
  int k = 1;
  for (int f = 0; f < kFingerCount; ++f) {
    for (int j = 0; j < 3; ++j, ++k) {
      Capsule& c = out->capsule[k];
      c.a = cam(joints[f][j]);
      c.b = cam(joints[f][j + 1]);
      c.r = static_cast<float>(segment_radius(g, f, j));
      c.part = kPartGlove;
    }
  }
  for (int i = 0; i < 4; ++i) {
    out->slab[0].corner[i] = cam(h.palm[i]);
    out->slab[1].corner[i] = cam(h.wrist[i]);
  }
  out->slab[0].r = static_cast<float>(h.palm_radius);
  out->slab[1].r = static_cast<float>(h.wrist_radius);
  Slab& thenar = out->slab[2];
  thenar.count = 3;
  thenar.corner = {cam(joints[kThumb][0]), cam(joints[kThumb][1]), cam(h.web), cam(h.web)};
  thenar.r = static_cast<float>(h.thenar_radius);
  for (Slab& s : out->slab) s.part = kPartGlove;
}

}  // namespace detail

HandSkeleton forward_kinematics(const HandGeometry& geometry, const HandPose& pose) {
  const detail::HandLayout h = detail::hand_layout(geometry);
  const auto joints = detail::hand_frame_joints(geometry, h, pose.shape);
  HandSkeleton s;
  s.rotation = wrist_rotation(pose.wrist);
  s.wrist = pose.wrist_position;
  s.palm_normal = s.rotation * Eigen::Vector3d::UnitZ();
  for (int f = 0; f < kFingerCount; ++f)
    for (int j = 0; j < 4; ++j) s.joints[f][j] = s.rotation * joints[f][j] + pose.wrist_position;
  return s;
}

}  // namespace afeis::synth
