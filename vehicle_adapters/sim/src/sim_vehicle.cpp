// The simulated vehicle: capabilities from the configuration, a kinematic
// model advanced in step(dt).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "afeis/vehicle/sim.hpp"

namespace afeis::vehicle {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = 1e-9;  // "there": distances [m], angles [deg], times [s]

double to_rad(double degrees) { return degrees * kPi / 180.0; }
double to_deg(double radians) { return radians * 180.0 / kPi; }

// [0, 360)
double wrap_deg(double a) {
  double r = std::fmod(a, 360.0);
  if (r < 0.0) r += 360.0;
  return r >= 360.0 ? 0.0 : r;
}

// "2", "1.5", "0.33": metres as a person reads them in a reason.
std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s = buf;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s + " m";
}

// Moves (x, y) towards (tx, ty) by at most `step` [m]; true when there (snapped).
bool move_towards(double& x, double& y, double tx, double ty, double step) {
  const double dx = tx - x, dy = ty - y;
  const double d = std::hypot(dx, dy);
  if (d <= step + kEps) {
    x = tx;
    y = ty;
    return true;
  }
  x += dx / d * step;
  y += dy / d * step;
  return false;
}

// Moves `v` towards `target` by at most `step`; true when there (snapped).
bool approach(double& v, double target, double step) {
  if (std::fabs(target - v) <= step + kEps) {
    v = target;
    return true;
  }
  v += target > v ? step : -step;
  return false;
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

std::string check_positive(const char* field, double v, const char* unit) {
  if (positive(v)) return "";
  char buf[160];
  std::snprintf(buf, sizeof buf, "sim: %s must be > 0 %s, got %g", field, unit, v);
  return buf;
}

SimConfig sanitized(SimConfig c) {
  const SimConfig d;
  if (!positive(c.speed)) c.speed = d.speed;
  if (!positive(c.vertical_speed)) c.vertical_speed = d.vertical_speed;
  if (!positive(c.yaw_rate)) c.yaw_rate = d.yaw_rate;
  if (!positive(c.max_depth)) c.max_depth = d.max_depth;
  if (!positive(c.max_distance)) c.max_distance = d.max_distance;
  if (!(std::isfinite(c.battery_drain) && c.battery_drain >= 0.0)) c.battery_drain = d.battery_drain;
  if (!positive(c.photo_s)) c.photo_s = d.photo_s;
  if (!positive(c.time_scale)) c.time_scale = d.time_scale;
  if (!check_follow_config(c.follow).ok()) c.follow = d.follow;
  for (auto it = c.locations.begin(); it != c.locations.end();) {
    Location& l = it->second;
    if (it->first.empty() || !std::isfinite(l.x) || !std::isfinite(l.y) || !std::isfinite(l.depth)) {
      it = c.locations.erase(it);
      continue;
    }
    l.depth = std::clamp(l.depth, 0.0, c.max_depth);
    ++it;
  }
  return c;
}

Capabilities sim_capabilities(const SimConfig& c) {
  const ArgumentSpec distance{"m", 0.0, c.max_distance, {}};
  const ArgumentSpec vertical{"m", 0.0, c.max_depth, {}};
  const ArgumentSpec angle{"deg", 0.0, 360.0, {}};
  Capabilities caps;
  caps.kind = "sim";
  caps.commands = {
      {"FORWARD", 1, 1, {distance}, "move ahead d metres"},
      {"BACK", 1, 1, {distance}, "move back d metres"},
      {"LEFT", 1, 1, {distance}, "move sideways to the left d metres, no turn"},
      {"RIGHT", 1, 1, {distance}, "move sideways to the right d metres, no turn"},
      {"UP", 1, 1, {vertical}, "rise d metres"},
      {"DOWN", 1, 1, {vertical}, "descend d metres"},
      {"TURN_LEFT", 1, 1, {angle}, "yaw left by a degrees"},
      {"TURN_RIGHT", 1, 1, {angle}, "yaw right by a degrees"},
      {"SURFACE", 0, 0, {}, "ascend to depth 0"},
      {"HOVER", 1, 1, {{"s", 0.0, 600.0, {}}}, "hold position for t seconds"},
      {"SNAPSHOT", 0, 1, {{"s", 0.0, 60.0, {}}},
       "no argument: one photo; interval > 0: a photo every interval seconds for the rest of the program; 0 stops"},
      {"CIRCLE", 0, 1, {{"m", 0.1, 50.0, {}}}, "one full circle of radius r metres (default 1)"},
  };
  std::vector<std::string> names;
  for (const auto& [name, loc] : c.locations) names.push_back(name);
  if (!names.empty()) {
    caps.commands.push_back({"GOTO", 1, 1, {{"", 0.0, 0.0, names}}, "go to a pre-defined location"});
  }
  caps.commands.push_back({"FOLLOW", 0, 1, {{"s", 0.0, 600.0, {}}},
                           "follow the diver's glove (keep it centred, at a set size) for t seconds; no argument: until the next program or ABORT; fails when the diver is lost"});
  caps.commands.push_back({"RETURN", 0, 0, {}, "go back to where the program started"});
  return caps;
}

Progress running(bool until_stopped = false) { return Progress{Progress::Kind::kRunning, {}, until_stopped}; }
Progress done() { return Progress{Progress::Kind::kDone, {}, false}; }
Progress failed(std::string why) { return Progress{Progress::Kind::kFailed, std::move(why), false}; }

}  // namespace

Status check_sim_config(const SimConfig& c) {
  for (const std::string& e : {check_positive("speed", c.speed, "m/s"),
                               check_positive("vertical_speed", c.vertical_speed, "m/s"),
                               check_positive("yaw_rate", c.yaw_rate, "deg/s"),
                               check_positive("max_depth", c.max_depth, "m"),
                               check_positive("max_distance", c.max_distance, "m"),
                               check_positive("photo_s", c.photo_s, "s"),
                               check_positive("time_scale", c.time_scale, "")}) {
    if (!e.empty()) return Error{e};
  }
  if (!(std::isfinite(c.battery_drain) && c.battery_drain >= 0.0)) {
    return Error{"sim: battery_drain must be >= 0 per s, got " + std::to_string(c.battery_drain)};
  }
  if (auto st = check_follow_config(c.follow); !st.ok()) return Error{"sim: " + st.message()};
  for (const auto& [name, l] : c.locations) {
    if (name.empty()) return Error{"sim: a location has no name"};
    if (!std::isfinite(l.x) || !std::isfinite(l.y) || !(l.depth >= 0.0 && l.depth <= c.max_depth)) {
      return Error{"sim: location " + name + " must have finite x, y and a depth in [0, " +
                   metres(c.max_depth) + "]"};
    }
  }
  return Status::Ok();
}

SimVehicle::SimVehicle(SimConfig config)
    : config_(sanitized(std::move(config))), capabilities_(sim_capabilities(config_)), servo_(config_.follow) {}

void SimVehicle::on_hand(const HandSighting& sighting) {
  HandSighting s = sighting;
  s.age_s *= config_.time_scale;  // real seconds ago, in simulated ones
  servo_.on_hand(s, time_s_);
}

void SimVehicle::begin_program() { home_ = Location{state_.x, state_.y, state_.depth}; }

void SimVehicle::end_program() {
  interval_s_ = 0.0;
  interval_timer_s_ = 0.0;
}

Status SimVehicle::start(const interpreter::Command& command) {
  Status s = check_command(capabilities_, command);
  if (!s.ok()) return s;
  if (state_.battery <= 0.0) return Error{"battery empty"};

  const std::string& name = command.name;
  const bool has_arg = !command.args.empty();
  const double arg = has_arg && command.args[0].is_number ? command.args[0].number : 0.0;
  Task t;
  auto translate = [&](double relative_deg) {
    const double a = to_rad(state_.heading + relative_deg);
    t.op = Op::kTranslate;
    t.target = Location{state_.x + arg * std::cos(a), state_.y + arg * std::sin(a), state_.depth};
  };
  auto vertical = [&](double want) {
    t.op = Op::kVertical;
    t.target.depth = want;
    if (want > config_.max_depth + kEps) {
      t.target.depth = config_.max_depth;
      t.limit_reason = "reached the maximum depth " + metres(config_.max_depth) + ", " +
                       metres(want - config_.max_depth) + " short";
    } else if (want < -kEps) {
      t.target.depth = 0.0;
      t.limit_reason = "reached the surface, " + metres(-want) + " short";
    } else {
      t.target.depth = std::clamp(want, 0.0, config_.max_depth);
    }
  };
  auto go_to = [&](const Location& where) {
    t.op = Op::kGoto;
    t.target = where;
  };
  auto hold = [&](double seconds) {
    t.op = Op::kHold;
    t.remaining = seconds;
  };

  if (name == "FORWARD") {
    translate(0.0);
  } else if (name == "BACK") {
    translate(180.0);
  } else if (name == "RIGHT") {
    translate(90.0);
  } else if (name == "LEFT") {
    translate(-90.0);
  } else if (name == "DOWN") {
    vertical(state_.depth + arg);
  } else if (name == "UP") {
    vertical(state_.depth - arg);
  } else if (name == "SURFACE") {
    vertical(0.0);
  } else if (name == "TURN_RIGHT" || name == "TURN_LEFT") {
    t.op = Op::kTurn;
    t.sign = name == "TURN_RIGHT" ? 1.0 : -1.0;
    t.remaining = arg;
    t.end_heading = wrap_deg(state_.heading + t.sign * arg);
  } else if (name == "HOVER") {
    hold(arg);
  } else if (name == "FOLLOW") {
    t.op = Op::kFollow;
    t.remaining = arg;
    t.forever = !has_arg;
    servo_.start(time_s_);
  } else if (name == "SNAPSHOT") {
    if (has_arg && arg <= 0.0) {
      interval_s_ = 0.0;  // SNAPSHOT 0: interval photos off, nothing else
      hold(0.0);
    } else {
      t.op = Op::kPhoto;
      t.remaining = config_.photo_s;
      t.interval = has_arg ? std::max(arg, config_.photo_s) : 0.0;
    }
  } else if (name == "CIRCLE") {
    const double r = has_arg ? arg : 1.0;
    const double right = to_rad(state_.heading + 90.0);
    t.op = Op::kCircle;
    t.radius = r;
    t.centre = Location{state_.x + r * std::cos(right), state_.y + r * std::sin(right), state_.depth};
    t.origin = Location{state_.x, state_.y, state_.depth};
    t.end_heading = state_.heading;
    t.rate = std::min(config_.speed / r, to_rad(config_.yaw_rate));
    t.remaining = 2.0 * kPi;
  } else if (name == "GOTO") {
    go_to(config_.locations.at(command.args[0].name));  // the name was checked above
  } else if (name == "RETURN") {
    go_to(home_);
  } else {
    // In capabilities_ but not modelled here: a bug in this file.
    return Error{"the simulator does not model " + name};
  }
  task_ = t;
  last_ = running(t.op == Op::kFollow && t.forever);
  return Status::Ok();
}

Progress SimVehicle::step(double dt_s) {
  const double dt = std::isfinite(dt_s) && dt_s > 0.0 ? dt_s * config_.time_scale : 0.0;
  time_s_ += dt;

  if (state_.battery > 0.0) {
    state_.battery -= config_.battery_drain * dt;
    if (state_.battery <= 0.0) {
      state_.battery = 0.0;
      state_.faults.push_back("battery empty");
      interval_s_ = 0.0;
      if (task_) {
        task_.reset();
        last_ = failed("battery empty");
      }
      return last_;
    }
  }

  if (interval_s_ > 0.0) {
    interval_timer_s_ += dt;
    const double n = std::floor(interval_timer_s_ / interval_s_);
    state_.snapshots += static_cast<int>(n);
    interval_timer_s_ -= n * interval_s_;
  }

  if (task_) {
    last_ = advance(*task_, dt);
    if (last_.kind != Progress::Kind::kRunning) task_.reset();
  }
  return last_;
}

void SimVehicle::stop() {
  // The model has no inertia: dropping the task is halting at once.
  if (task_) {
    task_.reset();
    last_ = failed("stopped");
  }
}

Progress SimVehicle::advance(Task& t, double dt) {
  VehicleState& s = state_;
  switch (t.op) {
    case Op::kTranslate:
      return move_towards(s.x, s.y, t.target.x, t.target.y, config_.speed * dt) ? done() : running();

    case Op::kVertical:
      if (!approach(s.depth, t.target.depth, config_.vertical_speed * dt)) return running();
      return t.limit_reason.empty() ? done() : failed(t.limit_reason);

    case Op::kTurn: {
      const double turn = config_.yaw_rate * dt;
      if (t.remaining <= turn + kEps) {
        s.heading = t.end_heading;
        return done();
      }
      t.remaining -= turn;
      s.heading = wrap_deg(s.heading + t.sign * turn);
      return running();
    }

    case Op::kHold:
      t.remaining -= dt;
      return t.remaining <= kEps ? done() : running();

    case Op::kPhoto:
      t.remaining -= dt;
      if (t.remaining > kEps) return running();
      ++s.snapshots;
      if (t.interval > 0.0) {
        interval_s_ = t.interval;
        interval_timer_s_ = 0.0;
      }
      return done();

    case Op::kCircle: {
      const double turn = t.rate * dt;  // [rad]
      if (t.remaining <= turn + kEps) {
        s.x = t.origin.x;
        s.y = t.origin.y;
        s.heading = t.end_heading;
        return done();
      }
      t.remaining -= turn;
      const double swept = 2.0 * kPi - t.remaining;  // [rad]
      const double a = to_rad(t.end_heading - 90.0) + swept;  // from the centre to the vehicle
      s.x = t.centre.x + t.radius * std::cos(a);
      s.y = t.centre.y + t.radius * std::sin(a);
      s.heading = wrap_deg(t.end_heading + to_deg(swept));
      return running();
    }

    case Op::kGoto: {
      const bool level = approach(s.depth, t.target.depth, config_.vertical_speed * dt);
      double left = dt;  // time for turning first, then for the straight line [s]
      const double dx = t.target.x - s.x, dy = t.target.y - s.y;
      bool there = std::hypot(dx, dy) <= kEps;
      if (!there) {
        const double bearing = wrap_deg(to_deg(std::atan2(dy, dx)));
        double diff = wrap_deg(bearing - s.heading);  // shortest way round, (-180, 180]
        if (diff > 180.0) diff -= 360.0;
        const double turn_s = std::fabs(diff) / config_.yaw_rate;
        if (turn_s > left) {
          s.heading = wrap_deg(s.heading + (diff > 0.0 ? 1.0 : -1.0) * config_.yaw_rate * left);
          left = 0.0;
        } else {
          s.heading = bearing;
          left -= turn_s;
        }
        if (left > 0.0) there = move_towards(s.x, s.y, t.target.x, t.target.y, config_.speed * left);
      }
      return there && level ? done() : running();
    }

    case Op::kFollow: {
      const FollowServo::Output o = servo_.update(time_s_);
      if (o.lost) {
        char why[96];
        std::snprintf(why, sizeof why, "lost the diver: no hand seen for %g s", config_.follow.lost_after_s);
        return failed(why);
      }
      const FollowSetpoint& sp = o.setpoint;
      s.heading = wrap_deg(s.heading + std::clamp(sp.yaw_rate, -config_.yaw_rate, config_.yaw_rate) * dt);
      const double surge = std::clamp(sp.surge, -config_.speed, config_.speed) * dt;
      s.x += surge * std::cos(to_rad(s.heading));
      s.y += surge * std::sin(to_rad(s.heading));
      const double heave = std::clamp(sp.heave, -config_.vertical_speed, config_.vertical_speed) * dt;
      s.depth = std::clamp(s.depth + heave, 0.0, config_.max_depth);
      if (t.forever) return running(true);
      t.remaining -= dt;
      return t.remaining <= kEps ? done() : running();
    }
  }
  return failed("unknown task");
}

std::unique_ptr<Adapter> make_sim(SimConfig config) { return std::make_unique<SimVehicle>(std::move(config)); }

}  // namespace afeis::vehicle
