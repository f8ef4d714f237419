// Blends of hand shapes and wrist poses: the transient hands between gestures.
#include "afeis/synth/hand.hpp"
#include "afeis/synth/hand_render.hpp"

namespace afeis::synth {

namespace {
double lerp(double a, double b, double t) { return a + (b - a) * t; }
}  // namespace

HandShape blend(const HandShape& a, const HandShape& b, double t) {
  HandShape out;
  for (int f = 0; f < kFingerCount; ++f) {
    for (int j = 0; j < 3; ++j) out.flex[f][j] = lerp(a.flex[f][j], b.flex[f][j], t);
    out.spread[f] = lerp(a.spread[f], b.spread[f], t);
  }
  out.thumb_opposition = lerp(a.thumb_opposition, b.thumb_opposition, t);
  return out;
}

WristPose blend(const WristPose& a, const WristPose& b, double t) {
  return WristPose{lerp(a.roll, b.roll, t), lerp(a.pitch, b.pitch, t), lerp(a.yaw, b.yaw, t)};
}

Camera Camera::scaled(int w, int h) const {
  Camera c = *this;
  const double sx = static_cast<double>(w) / width, sy = static_cast<double>(h) / height;
  c.width = w;
  c.height = h;
  c.fx *= sx;
  c.cx *= sx;
  c.fy *= sy;
  c.cy *= sy;
  return c;
}

}  // namespace afeis::synth
