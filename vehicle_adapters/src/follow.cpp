// FOLLOW's visual servo: the control law of follow.hpp.
#include "afeis/vehicle/follow.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace afeis::vehicle {
namespace {

// 0 within ±band, else e moved towards 0 by band: no step at the band's edge.
double dead(double e, double band) {
  if (std::abs(e) <= band) return 0.0;
  return e > 0.0 ? e - band : e + band;
}

double clamp_abs(double v, double limit) { return std::clamp(v, -limit, limit); }

Status bad(const char* field, const char* rule, const char* unit, double v) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "follow: %s must be %s%s, got %g", field, rule, unit, v);
  return Error{buf};
}

}  // namespace

Status check_follow_config(const FollowConfig& c) {
  auto finite = [](double v) { return std::isfinite(v); };
  if (!(finite(c.target_height) && c.target_height > 0.0 && c.target_height < 1.0)) {
    return bad("target_height", "in (0, 1)", "", c.target_height);
  }
  struct Gain {
    const char* field;
    double v;
    const char* unit;
  };
  for (const Gain& g : {Gain{"yaw_gain", c.yaw_gain, " deg/s"}, Gain{"heave_gain", c.heave_gain, " m/s"},
                        Gain{"surge_gain", c.surge_gain, " m/s"}}) {
    if (!(finite(g.v) && g.v >= 0.0)) return bad(g.field, ">= 0", g.unit, g.v);
  }
  for (const Gain& g : {Gain{"max_yaw_rate", c.max_yaw_rate, " deg/s"}, Gain{"max_heave", c.max_heave, " m/s"},
                        Gain{"max_surge", c.max_surge, " m/s"}, Gain{"lost_after_s", c.lost_after_s, " s"}}) {
    if (!(finite(g.v) && g.v > 0.0)) return bad(g.field, "> 0", g.unit, g.v);
  }
  if (!(finite(c.dead_band) && c.dead_band >= 0.0 && c.dead_band < 0.5)) {
    return bad("dead_band", "in [0, 0.5)", "", c.dead_band);
  }
  if (!(finite(c.coast_s) && c.coast_s >= 0.0 && c.coast_s <= c.lost_after_s)) {
    return bad("coast_s", "in [0, lost_after_s]", " s", c.coast_s);
  }
  return Status::Ok();
}

void FollowServo::start(double now_s) {
  start_s_ = now_s;
  seen_ = false;
  last_ = FollowSetpoint{};
}

void FollowServo::on_hand(const HandSighting& s, double now_s) {
  if (s.width <= 0 || s.height <= 0 || s.image_width <= 0 || s.image_height <= 0) return;
  const double captured = now_s - std::max(0.0, std::isfinite(s.age_s) ? s.age_s : 0.0);
  if (captured < start_s_ || (seen_ && captured < seen_s_)) return;  // before FOLLOW, or out of order
  const double half_w = 0.5 * s.image_width, half_h = 0.5 * s.image_height;
  const double ex = (s.x + 0.5 * s.width - half_w) / half_w;
  const double ey = (s.y + 0.5 * s.height - half_h) / half_h;
  const double es = (c_.target_height - static_cast<double>(s.height) / s.image_height) / c_.target_height;
  last_.yaw_rate = clamp_abs(c_.yaw_gain * dead(ex, c_.dead_band), c_.max_yaw_rate);
  last_.heave = clamp_abs(c_.heave_gain * dead(ey, c_.dead_band), c_.max_heave);
  last_.surge = clamp_abs(c_.surge_gain * dead(es, c_.dead_band), c_.max_surge);
  seen_ = true;
  seen_s_ = captured;
}

FollowServo::Output FollowServo::update(double now_s) const {
  Output o;
  o.unseen_s = std::max(0.0, now_s - (seen_ ? seen_s_ : start_s_));
  o.in_sight = seen_ && o.unseen_s <= c_.coast_s;
  // Out of sight: hold station rather than act on an old picture.
  if (o.in_sight) o.setpoint = last_;
  o.lost = o.unseen_s > c_.lost_after_s;
  return o;
}

}  // namespace afeis::vehicle
