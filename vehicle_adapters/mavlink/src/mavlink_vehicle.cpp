#include "afeis/vehicle/mavlink.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <vector>

#include "afeis/mavlink/messages.hpp"

namespace afeis::vehicle {

namespace {

namespace mv = afeis::mavlink;

constexpr double kNever = -1e18;
constexpr double kPi = 3.14159265358979323846;
constexpr double kSetpointPeriod = 0.5;    // resend targets [s]
constexpr double kManualPeriod = 0.1;      // MANUAL_CONTROL while armed [s]
constexpr double kHeartbeatPeriod = 1.0;   // our HEARTBEAT [s]
constexpr double kStatusShown = 10.0;      // an error STATUSTEXT stays in the faults [s]
constexpr double kReasonWindow = 2.0;      // a refusal's reason: STATUSTEXT of the last [s]
constexpr double kSilenceLogged = 10.0;    // no autopilot this long after start: said once [s]
constexpr int kCirclePoints = 16;

double wrap360(double deg) {
  double h = std::fmod(deg, 360.0);
  if (h < 0) h += 360.0;
  return h;
}
// The signed difference a - b in (-180, 180].
double angle_diff(double a, double b) {
  double d = wrap360(a - b);
  return d > 180.0 ? d - 360.0 : d;
}
std::string meters(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f m", v);
  return buf;
}
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

const char* result_name(std::uint8_t r) {
  switch (r) {
    case mv::mav::kResultAccepted: return "ACCEPTED";
    case mv::mav::kResultTemporarilyRejected: return "TEMPORARILY_REJECTED";
    case mv::mav::kResultDenied: return "DENIED";
    case mv::mav::kResultUnsupported: return "UNSUPPORTED";
    case mv::mav::kResultFailed: return "FAILED";
    case mv::mav::kResultInProgress: return "IN_PROGRESS";
    default: return "UNKNOWN";
  }
}

std::string mode_name(std::uint32_t m) {
  switch (m) {
    case mv::sub_mode::kStabilize: return "STABILIZE";
    case mv::sub_mode::kAcro: return "ACRO";
    case mv::sub_mode::kAltHold: return "ALT_HOLD";
    case mv::sub_mode::kAuto: return "AUTO";
    case mv::sub_mode::kGuided: return "GUIDED";
    case mv::sub_mode::kCircle: return "CIRCLE";
    case mv::sub_mode::kSurface: return "SURFACE";
    case mv::sub_mode::kPosHold: return "POSHOLD";
    case mv::sub_mode::kManual: return "MANUAL";
    default: return "mode " + std::to_string(m);
  }
}

// until_stopped: FOLLOW without a time.
Progress running(bool until_stopped) { return Progress{Progress::Kind::kRunning, {}, until_stopped}; }
Progress done() { return Progress{Progress::Kind::kDone, {}, false}; }
Progress failed(std::string why) { return Progress{Progress::Kind::kFailed, std::move(why), false}; }

class MavlinkVehicle : public Adapter {
 public:
  MavlinkVehicle(MavlinkConfig config, std::unique_ptr<mv::Link> link)
      : c_(std::move(config)), link_(std::move(link)), encoder_(c_.sysid, c_.compid) {
    if (c_.signing_key) {
      encoder_.enable_signing(*c_.signing_key, c_.signing_link_id);
      parser_.enable_signing(*c_.signing_key, c_.signing_require);
    }
    log(AdapterLog::Level::kInfo, "mavlink: waiting for the autopilot's heartbeat on " + link_->describe());
  }

  ~MavlinkVehicle() override {
    // The service stops: no thrust, then hold or disarm; from here on the
    // autopilot's own failsafes act (docs/mavlink.md).
    if (!heard_ || lost_) return;
    sticks_ = Sticks{};
    send_manual();
    if (c_.stop_action == MavlinkConfig::Action::kDisarm) {
      send_command(mv::mav::kCmdComponentArmDisarm, 0);
    } else {
      send_command(mv::mav::kCmdDoSetMode, mv::mav::kModeFlagCustomModeEnabled, mv::sub_mode::kAltHold);
      send_depth_target(depth_);
    }
  }

  Capabilities capabilities() const override {
    const ArgumentSpec distance{"m", 0.0, c_.max_distance, {}};
    const ArgumentSpec vertical{"m", 0.0, c_.max_depth, {}};
    const ArgumentSpec angle{"deg", 0.0, 360.0, {}};
    const bool pos = has_position();
    const std::string how = pos ? " (position target)" : " (dead reckoning: timed thrust at " +
                                                              number(c_.calibrated_speed) + " m/s)";
    Capabilities caps;
    caps.kind = "mavlink";
    caps.commands = {
        {"FORWARD", 1, 1, {distance}, "move ahead d metres" + how},
        {"BACK", 1, 1, {distance}, "move back d metres" + how},
        {"LEFT", 1, 1, {distance}, "move sideways to the left d metres, no turn" + how},
        {"RIGHT", 1, 1, {distance}, "move sideways to the right d metres, no turn" + how},
        {"UP", 1, 1, {vertical}, "rise d metres (depth hold target)"},
        {"DOWN", 1, 1, {vertical}, "descend d metres (depth hold target)"},
        {"TURN_LEFT", 1, 1, {angle}, "yaw left by a degrees (heading target)"},
        {"TURN_RIGHT", 1, 1, {angle}, "yaw right by a degrees (heading target)"},
        {"SURFACE", 0, 0, {}, "ascend to depth 0"},
        {"HOVER", 1, 1, {{"s", 0.0, 600.0, {}}}, "hold depth and heading for t seconds"},
        {"SNAPSHOT", 0, 1, {{"s", 0.0, 60.0, {}}},
         "no argument: one photo by the camera's recognizer; interval > 0: a photo every interval seconds for "
         "the rest of the program; 0 stops"},
        {"FOLLOW", 0, 1, {{"s", 0.0, 600.0, {}}},
         "follow the diver's glove in the camera (keep it centred, at a set size; sticks in depth hold) for t "
         "seconds; no argument: until the next program or ABORT; fails when the diver is lost"},
    };
    if (pos) {
      caps.commands.push_back({"CIRCLE", 0, 1, {{"m", 0.1, c_.max_distance, {}}},
                               "one full clockwise circle of radius r metres (default 1)"});
      std::vector<std::string> names;
      for (const auto& [name, loc] : c_.locations) names.push_back(name);
      if (!names.empty()) caps.commands.push_back({"GOTO", 1, 1, {{"", 0.0, 0.0, names}}, "go to a configured location"});
      caps.commands.push_back({"RETURN", 0, 0, {}, "go back to where the program started"});
    }
    return caps;
  }

  void begin_program() override { home_ = {x_, y_, depth_setpoint_.value_or(depth_)}; }

  void end_program() override { interval_s_ = 0.0; }

  Status start(const interpreter::Command& command) override {
    if (!heard_) return Error{"no heartbeat from the autopilot yet on " + link_->describe()};
    if (lost_) return Error{lost_reason()};
    const std::string& n = command.name;
    const double a = !command.args.empty() && command.args[0].is_number ? command.args[0].number : 0.0;
    Task t;
    t.started = now_;
    if (n == "UP" || n == "DOWN" || n == "SURFACE") {
      const double base = depth_setpoint_.value_or(depth_);
      double want = n == "SURFACE" ? 0.0 : n == "DOWN" ? base + a : base - a;
      if (want > c_.max_depth) {
        t.limit_reason = "reached the maximum depth " + number(c_.max_depth) + " m, " + meters(want - c_.max_depth) + " short";
        want = c_.max_depth;
      } else if (want < 0.0) {
        t.limit_reason = "reached the surface, " + meters(-want) + " short";
        want = 0.0;
      }
      t.kind = Task::Kind::kDepth;
      t.target_depth = want;
      t.timeout = std::abs(want - depth_) / c_.vertical_speed;
    } else if (n == "TURN_LEFT" || n == "TURN_RIGHT") {
      const double base = heading_setpoint_.value_or(heading_);
      t.kind = Task::Kind::kHeading;
      t.target_heading = wrap360(base + (n == "TURN_RIGHT" ? a : -a));
      t.timeout = a / c_.yaw_rate;
    } else if (n == "FORWARD" || n == "BACK" || n == "LEFT" || n == "RIGHT") {
      // Body frame: forward along the heading, right 90 degrees clockwise of it.
      const double h = heading_setpoint_.value_or(heading_) * kPi / 180.0;
      const double fwd = n == "FORWARD" ? a : n == "BACK" ? -a : 0.0;
      const double right = n == "RIGHT" ? a : n == "LEFT" ? -a : 0.0;
      if (has_position()) {
        t.kind = Task::Kind::kPosition;
        t.waypoints = {{x_ + fwd * std::cos(h) - right * std::sin(h), y_ + fwd * std::sin(h) + right * std::cos(h)}};
        t.timeout = a / c_.horizontal_speed;
      } else {
        t.kind = Task::Kind::kTimed;
        t.duration = a / c_.calibrated_speed;
        const double stick = c_.timed_thrust * 1000.0;
        t.stick_x = static_cast<std::int16_t>(std::lround(fwd > 0 ? stick : fwd < 0 ? -stick : 0));
        t.stick_y = static_cast<std::int16_t>(std::lround(right > 0 ? stick : right < 0 ? -stick : 0));
        t.dir_x = (fwd * std::cos(h) - right * std::sin(h)) / std::max(a, 1e-9);
        t.dir_y = (fwd * std::sin(h) + right * std::cos(h)) / std::max(a, 1e-9);
      }
    } else if (n == "HOVER") {
      t.kind = Task::Kind::kHold;
      t.duration = a;
    } else if (n == "FOLLOW") {
      t.kind = Task::Kind::kFollow;
      t.duration = a;
      t.forever = command.args.empty();
    } else if (n == "SNAPSHOT") {
      t.kind = Task::Kind::kPhoto;
      t.duration = c_.photo_s;
      t.needs_arm = false;
      if (!command.args.empty()) {
        interval_s_ = a > 0 ? std::max(a, c_.photo_s) : 0.0;
        interval_timer_s_ = 0.0;
        if (a <= 0) t.duration = 0.0;  // SNAPSHOT 0 ends interval photos, takes none
      }
      if (t.duration > 0) ++snapshots_;
    } else if (n == "GOTO" || n == "RETURN" || n == "CIRCLE") {
      if (!has_position()) {
        return Error{n + " needs a position estimate (DVL or USBL), and the autopilot reports none"};
      }
      t.kind = Task::Kind::kPosition;
      if (n == "GOTO") {
        const std::string name = command.args.empty() ? "" : command.args[0].name;
        const auto it = c_.locations.find(name);
        if (it == c_.locations.end()) return Error{"no location " + name + " is configured"};
        t.waypoints = {{it->second.x, it->second.y}};
        t.target_depth = std::min(it->second.depth, c_.max_depth);
        t.set_depth = true;
      } else if (n == "RETURN") {
        t.waypoints = {{home_.x, home_.y}};
        t.target_depth = home_.depth;
        t.set_depth = true;
      } else {
        const double r = command.args.empty() ? 1.0 : a;
        const double h = heading_ * kPi / 180.0;
        // Centre r to the right; clockwise seen from above is increasing bearing.
        const double cx = x_ - r * std::sin(h), cy = y_ + r * std::cos(h);
        const double start = std::atan2(y_ - cy, x_ - cx);
        for (int i = 1; i <= kCirclePoints; ++i) {
          const double b = start + 2.0 * kPi * i / kCirclePoints;
          t.waypoints.push_back({cx + r * std::cos(b), cy + r * std::sin(b)});
        }
      }
      double length = 0.0, px = x_, py = y_;
      for (const auto& [wx, wy] : t.waypoints) {
        length += std::hypot(wx - px, wy - py);
        px = wx;
        py = wy;
      }
      t.timeout = length / c_.horizontal_speed;
    } else {
      return Error{"the MAVLink adapter has no command " + n};
    }
    t.name = n;
    t.mode = t.kind == Task::Kind::kPosition ? mv::sub_mode::kGuided : mv::sub_mode::kAltHold;
    if (t.kind == Task::Kind::kPhoto) t.phase = Task::Phase::kRun;
    t.deadline = t.forever ? std::numeric_limits<double>::infinity()
                           : now_ + c_.command_timeout_factor * (t.timeout + t.duration) + 10.0;
    task_ = std::move(t);
    last_ = running(task_->forever);
    return Status::Ok();
  }

  Progress step(double dt) override {
    if (!std::isfinite(dt) || dt < 0) dt = 0;
    now_ += dt;
    receive();
    check_heartbeat();
    run_lights();
    if (task_) {
      advance(*task_, dt);
    } else if (now_ < hold_until_ && now_ - last_setpoint_ >= kSetpointPeriod / 2) {
      send_depth_target(hold_depth_);  // ABORT: the hold target again, in case one was lost
      last_setpoint_ = now_;
    }
    if (interval_s_ > 0 && heard_ && !lost_) {
      interval_timer_s_ += dt;
      if (interval_timer_s_ >= interval_s_) {
        interval_timer_s_ = 0.0;
        ++snapshots_;
      }
    }
    send_periodic();
    return last_;
  }

  void stop() override {
    if (task_) {
      task_.reset();
      last_ = failed("stopped");
    }
    sticks_ = Sticks{};
    interval_s_ = 0.0;
    if (!heard_ || lost_) return;
    send_manual();
    if (c_.abort_action == MavlinkConfig::Action::kDisarm) {
      send_command(mv::mav::kCmdComponentArmDisarm, 0);
      log(AdapterLog::Level::kWarning, "mavlink: stopped: disarming");
    } else {
      // Hold here: ALT_HOLD, and a depth target where the vehicle is now (an
      // ALT_HOLD already on would keep its old target).
      send_command(mv::mav::kCmdDoSetMode, mv::mav::kModeFlagCustomModeEnabled, mv::sub_mode::kAltHold);
      hold_depth_ = depth_;
      depth_setpoint_ = depth_;
      heading_setpoint_.reset();
      hold_until_ = now_ + 2.0;
      send_depth_target(depth_);
      last_setpoint_ = now_;
    }
  }

  void feedback(Feedback kind) override {
    if (c_.lights.channel <= 0) return;
    auto flash = [&](int n, double on_s) {
      for (int i = 0; i < n; ++i) {
        lights_.push_back({c_.lights.on_pwm, on_s});
        lights_.push_back({c_.lights.off_pwm, 0.2});
      }
    };
    switch (kind) {
      case Feedback::kSignalAccepted: flash(1, 0.2); break;
      case Feedback::kSignalRejected: flash(2, 0.2); break;
      case Feedback::kProgramAccepted: flash(1, 1.0); break;
      case Feedback::kProgramRejected: flash(3, 0.2); break;
    }
  }

  VehicleState state() const override {
    VehicleState s;
    s.x = x_;
    s.y = y_;
    s.depth = depth_;
    s.heading = heading_;
    s.battery = battery_;
    s.snapshots = snapshots_;
    if (!heard_) s.faults.push_back("waiting for the autopilot's heartbeat on " + link_->describe());
    if (lost_) s.faults.push_back(lost_reason());
    if (heard_ && !lost_ && system_status_ >= 5) {
      s.faults.push_back(system_status_ == 5 ? "autopilot failsafe (MAV_STATE_CRITICAL)" : "autopilot emergency");
    }
    for (const auto& t : texts_) {
      if (t.severity <= 3 && now_ - t.time <= kStatusShown) s.faults.push_back("autopilot: " + t.text);
    }
    return s;
  }

  std::vector<AdapterLog> take_log() override { return std::exchange(log_, {}); }

  void on_hand(const HandSighting& sighting) override { servo_.on_hand(sighting, now_); }

 private:
  struct Task {
    enum class Kind { kDepth, kHeading, kPosition, kTimed, kHold, kPhoto, kFollow };
    enum class Phase { kArm, kMode, kRun };
    Kind kind = Kind::kHold;
    Phase phase = Phase::kArm;
    std::string name;
    std::uint32_t mode = mv::sub_mode::kAltHold;
    bool needs_arm = true;
    double started = 0, deadline = 0, timeout = 0;
    double target_depth = 0, target_heading = 0;
    bool set_depth = false;                               // kPosition: also a depth (GOTO)
    std::vector<std::pair<double, double>> waypoints;     // kPosition (x north, y east)
    std::size_t waypoint = 0;
    double duration = 0, elapsed = 0;                     // kTimed, kHold, kPhoto, kFollow
    bool forever = false;                                 // kFollow without a time
    std::int16_t stick_x = 0, stick_y = 0;                // kTimed
    double dir_x = 0, dir_y = 0;                          // kTimed: unit direction, north/east
    double settled_since = kNever;
    std::string limit_reason;                             // kDepth: fails on arrival with this
    double request_sent = kNever;                         // arm or mode request
    int requests = 0;
  };
  struct Sticks {
    std::int16_t x = 0, y = 0, z = 500, r = 0;
  };
  struct Text {
    double time;
    int severity;
    std::string text;
  };
  struct Ack {
    double time;
    std::uint8_t result;
  };

  void log(AdapterLog::Level level, std::string text) { log_.push_back({level, std::move(text)}); }

  bool has_position() const { return c_.use_position && now_ - position_time_ <= c_.position_timeout_s; }

  // What the parser counted: "1234 frames, 3 lost, 0 with a bad CRC, 0 badly signed".
  std::string link_stats() const {
    const mv::ParserStats& p = parser_.stats();
    return std::to_string(p.frames) + " frames, " + std::to_string(p.lost) + " lost, " +
           std::to_string(p.crc_errors) + " with a bad CRC, " + std::to_string(p.bad_signatures + p.unsigned_rejected) +
           " unsigned or badly signed, " + std::to_string(p.replayed) + " replayed";
  }

  std::string lost_reason() const {
    return "autopilot heartbeat lost (none for " + number(c_.heartbeat_timeout_s) + " s on " + link_->describe() + ")";
  }

  // ---- sending

  void send_bytes(const std::vector<std::uint8_t>& frame) {
    if (auto st = link_->send(frame); !st.ok()) {
      if (!send_failing_) log(AdapterLog::Level::kError, "mavlink: " + st.message());
      send_failing_ = true;
    } else {
      send_failing_ = false;
    }
  }

  template <typename M>
  void send(const M& m) { send_bytes(encoder_.encode(m)); }

  void send_command(std::uint16_t command, float p1, float p2 = 0, float p3 = 0, float p4 = 0, float p5 = 0,
                    float p6 = 0, float p7 = 0) {
    mv::CommandLong m;
    m.target_system = c_.target_sysid;
    m.target_component = c_.target_compid;
    m.command = command;
    m.param1 = p1;
    m.param2 = p2;
    m.param3 = p3;
    m.param4 = p4;
    m.param5 = p5;
    m.param6 = p6;
    m.param7 = p7;
    acks_.erase(command);
    send(m);
  }

  std::uint32_t boot_ms() const { return static_cast<std::uint32_t>(now_ * 1000.0); }

  void send_depth_target(double depth) {
    mv::SetPositionTargetGlobalInt m;
    m.time_boot_ms = boot_ms();
    m.target_system = c_.target_sysid;
    m.target_component = c_.target_compid;
    m.coordinate_frame = mv::mav::kFrameGlobalInt;
    m.type_mask = 0x0DFB;  // everything ignored but z (bit 2, Z_IGNORE, clear)
    m.alt = static_cast<float>(-depth);
    send(m);
  }

  void send_heading_target(double heading_deg) {
    mv::SetAttitudeTarget m;
    m.time_boot_ms = boot_ms();
    m.target_system = c_.target_sysid;
    m.target_component = c_.target_compid;
    m.type_mask = 0x01 | 0x02 | 0x04 | 0x40;  // body rates and thrust ignored
    const double yaw = angle_diff(heading_deg, 0.0) * kPi / 180.0;
    m.q = {static_cast<float>(std::cos(yaw / 2)), 0.0f, 0.0f, static_cast<float>(std::sin(yaw / 2))};
    send(m);
  }

  void send_position_target(double x, double y, double depth) {
    mv::SetPositionTargetLocalNed m;
    m.time_boot_ms = boot_ms();
    m.target_system = c_.target_sysid;
    m.target_component = c_.target_compid;
    m.coordinate_frame = mv::mav::kFrameLocalNed;
    m.type_mask = 0x0DF8;  // positions only: velocities, accelerations, yaw and yaw rate ignored
    m.x = static_cast<float>(x);
    m.y = static_cast<float>(y);
    m.z = static_cast<float>(depth);
    send(m);
  }

  void send_manual() {
    const double limit = c_.max_thrust * 1000.0;
    auto clamp = [&](double v) { return static_cast<std::int16_t>(std::lround(std::clamp(v, -limit, limit))); };
    mv::ManualControl m;
    m.target = c_.target_sysid;
    m.x = clamp(sticks_.x);
    m.y = clamp(sticks_.y);
    const double heave = c_.max_thrust * 500.0;  // z is 500 +- 500 at full stick
    m.z = static_cast<std::int16_t>(500 + std::lround(std::clamp(sticks_.z - 500.0, -heave, heave)));
    m.r = clamp(sticks_.r);
    send(m);
    last_manual_ = now_;
  }

  void request_streams() {
    if (!c_.request_streams) return;
    const std::pair<std::uint32_t, double> rates[] = {{mv::Attitude::kId, 10}, {mv::GlobalPositionInt::kId, 5},
                                                      {mv::LocalPositionNed::kId, 5}, {mv::SysStatus::kId, 1},
                                                      {mv::ScaledPressure2::kId, 2}};
    for (const auto& [id, hz] : rates) {
      send_command(mv::mav::kCmdSetMessageInterval, static_cast<float>(id), static_cast<float>(1e6 / hz));
    }
  }

  void send_periodic() {
    if (now_ - last_heartbeat_ >= kHeartbeatPeriod) {
      mv::Heartbeat h;
      h.type = mv::mav::kTypeGcs;
      h.autopilot = mv::mav::kAutopilotInvalid;
      h.system_status = mv::mav::kStateActive;
      send(h);
      last_heartbeat_ = now_;
    }
    // Pilot input whenever the vehicle is (or is being) armed: ArduSub disarms
    // without it. Also while its heartbeat is lost (it was armed when last
    // heard): neutral sticks keep it holding depth if only our side is deaf.
    const bool arming = task_ && task_->phase == Task::Phase::kArm && task_->request_sent > kNever;
    if (heard_ && (armed_ || arming) && now_ - last_manual_ >= kManualPeriod) send_manual();
    // ArduSub's ALT_HOLD keeps an attitude target only for a moment, then
    // turns back to the heading it held before (seen in SITL): the heading a
    // turn reached is sent again for as long as no other command turns.
    const bool turning = task_ && (task_->kind == Task::Kind::kHeading || task_->kind == Task::Kind::kFollow);
    if (c_.turn_with == MavlinkConfig::TurnWith::kAttitudeTarget && heading_setpoint_ && !turning && heard_ &&
        !lost_ && armed_ && mode_ == mv::sub_mode::kAltHold && now_ - last_heading_hold_ >= kSetpointPeriod) {
      send_heading_target(*heading_setpoint_);
      last_heading_hold_ = now_;
    }
  }

  // ---- receiving

  void receive() {
    std::uint8_t buf[4096];
    for (int i = 0; i < 64; ++i) {
      auto n = link_->receive(buf, sizeof buf);
      if (!n.ok()) {
        if (!receive_failing_) log(AdapterLog::Level::kError, "mavlink: " + n.error().message);
        receive_failing_ = true;
        return;
      }
      receive_failing_ = false;
      if (*n == 0) break;
      parser_.push(buf, *n);
      while (auto f = parser_.next()) handle(*f);
    }
  }

  void handle(const mv::Frame& f) {
    if (f.sysid != c_.target_sysid) return;
    switch (f.msgid) {
      case mv::Heartbeat::kId: {
        if (f.compid != c_.target_compid) return;
        const auto h = mv::Heartbeat::unpack(f.payload);
        if (h.type != mv::mav::kTypeSubmarine) {
          if (!wrong_type_logged_) {
            log(AdapterLog::Level::kWarning, "mavlink: system " + std::to_string(f.sysid) + " is MAV_TYPE " +
                                                 std::to_string(h.type) + ", not a submarine (12); ignored");
          }
          wrong_type_logged_ = true;
          return;
        }
        const bool armed = (h.base_mode & mv::mav::kModeFlagSafetyArmed) != 0;
        if (!heard_) {
          log(AdapterLog::Level::kInfo, "mavlink: autopilot " + std::to_string(f.sysid) + " on " + link_->describe() +
                                            ": " + mode_name(h.custom_mode) + (armed ? ", armed" : ", disarmed"));
          request_streams();
        } else if (lost_) {
          log(AdapterLog::Level::kInfo,
              "mavlink: autopilot heartbeat back after " + number(std::round(now_ - last_vehicle_heartbeat_)) +
                  " s; the link so far: " + link_stats());
          request_streams();
        } else {
          if (armed != armed_) log(AdapterLog::Level::kInfo, std::string("mavlink: autopilot ") + (armed ? "armed" : "disarmed"));
          if (h.custom_mode != mode_) log(AdapterLog::Level::kInfo, "mavlink: autopilot mode " + mode_name(h.custom_mode));
        }
        if (!armed) {
          depth_setpoint_.reset();
          heading_setpoint_.reset();
        }
        heard_ = true;
        lost_ = false;
        armed_ = armed;
        mode_ = h.custom_mode;
        system_status_ = h.system_status;
        last_vehicle_heartbeat_ = now_;
        return;
      }
      case mv::GlobalPositionInt::kId: {
        const auto g = mv::GlobalPositionInt::unpack(f.payload);
        depth_ = std::max(0.0, -g.relative_alt / 1000.0);
        last_depth_ = now_;
        return;
      }
      case mv::VfrHud::kId:
        if (now_ - last_depth_ > 1.0) depth_ = std::max(0.0, -static_cast<double>(mv::VfrHud::unpack(f.payload).alt));
        return;
      case mv::Attitude::kId:
        heading_ = wrap360(mv::Attitude::unpack(f.payload).yaw * 180.0 / kPi);
        return;
      case mv::LocalPositionNed::kId: {
        const auto p = mv::LocalPositionNed::unpack(f.payload);
        if (!c_.use_position) return;
        if (!has_position()) log(AdapterLog::Level::kInfo, "mavlink: a position estimate: GOTO, RETURN, CIRCLE offered");
        x_ = p.x;
        y_ = p.y;
        position_time_ = now_;
        return;
      }
      case mv::SysStatus::kId: {
        const auto s = mv::SysStatus::unpack(f.payload);
        if (s.battery_remaining >= 0) battery_ = std::min(1.0, s.battery_remaining / 100.0);
        return;
      }
      case mv::CommandAck::kId: {
        const auto a = mv::CommandAck::unpack(f.payload);
        if (a.target_system != 0 && a.target_system != c_.sysid) return;
        acks_[a.command] = {now_, a.result};
        return;
      }
      case mv::StatusText::kId: {
        const auto t = mv::StatusText::unpack(f.payload);
        const auto level = t.severity <= 3 ? AdapterLog::Level::kError
                           : t.severity == 4 ? AdapterLog::Level::kWarning
                                             : AdapterLog::Level::kInfo;
        log(level, "autopilot: " + t.text);
        texts_.push_back({now_, t.severity, t.text});
        while (texts_.size() > 16 || (!texts_.empty() && now_ - texts_.front().time > kStatusShown)) texts_.pop_front();
        return;
      }
      default: return;
    }
  }

  void check_heartbeat() {
    if (!heard_ && !silence_logged_ && now_ >= kSilenceLogged) {
      // Said once: a wrong signing key or a wrong port looks like this; the counts tell them apart.
      log(AdapterLog::Level::kWarning, "mavlink: no heartbeat from the autopilot after " + number(kSilenceLogged) +
                                           " s on " + link_->describe() + "; the link so far: " + link_stats());
      silence_logged_ = true;
    }
    if (!heard_ || lost_) return;
    if (now_ - last_vehicle_heartbeat_ <= c_.heartbeat_timeout_s) return;
    lost_ = true;
    sticks_ = Sticks{};
    depth_setpoint_.reset();
    heading_setpoint_.reset();
    log(AdapterLog::Level::kError, "mavlink: " + lost_reason() + "; the link so far: " + link_stats());
    if (task_) {
      task_.reset();
      last_ = failed(lost_reason());
    }
  }

  // The autopilot's reason for a refusal: its last warnings.
  std::string recent_reason() const {
    std::string why;
    for (const auto& t : texts_) {
      if (t.severity <= 4 && now_ - t.time <= kReasonWindow) why += (why.empty() ? "" : "; ") + t.text;
    }
    return why;
  }

  // Sends `command` and waits for its COMMAND_ACK; true when accepted. A
  // refusal or no answer (after one resend) fails the task.
  bool request(Task& t, std::uint16_t command, float p1, float p2, const std::string& what) {
    const auto ack = acks_.find(command);
    if (t.request_sent > kNever && ack != acks_.end() && ack->second.time >= t.request_sent) {
      if (ack->second.result == mv::mav::kResultAccepted) {
        t.request_sent = kNever;
        t.requests = 0;
        return true;
      }
      if (ack->second.result != mv::mav::kResultInProgress) {
        const std::string why = recent_reason();
        finish(failed(what + " refused by the autopilot (" + result_name(ack->second.result) + ")" +
                      (why.empty() ? "" : ": " + why)));
        return false;
      }
    }
    if (t.request_sent == kNever || now_ - t.request_sent > c_.ack_timeout_s) {
      if (t.requests >= 2) {
        finish(failed("the autopilot did not answer " + what + " within " + number(c_.ack_timeout_s * 2) + " s"));
        return false;
      }
      send_command(command, p1, p2);
      t.request_sent = now_;
      ++t.requests;
    }
    return false;
  }

  void finish(Progress p) {
    sticks_ = Sticks{};
    task_.reset();
    last_ = std::move(p);
  }

  // Settled within tolerance for settle_s.
  bool settled(Task& t, bool within) {
    if (!within) {
      t.settled_since = kNever;
      return false;
    }
    if (t.settled_since == kNever) t.settled_since = now_;
    return now_ - t.settled_since >= c_.settle_s;
  }

  void advance(Task& t, double dt) {
    if (t.phase == Task::Phase::kArm) {
      if (!t.needs_arm || armed_) {
        t.phase = Task::Phase::kMode;
      } else if (request(t, mv::mav::kCmdComponentArmDisarm, 1, 0, "arming")) {
        armed_ = true;  // the next heartbeat confirms it
        t.phase = Task::Phase::kMode;
      } else {
        return;
      }
    }
    if (t.phase == Task::Phase::kMode) {
      if (!t.needs_arm || mode_ == t.mode) {
        t.phase = Task::Phase::kRun;
        last_setpoint_ = kNever;
      } else if (request(t, mv::mav::kCmdDoSetMode, mv::mav::kModeFlagCustomModeEnabled, static_cast<float>(t.mode),
                         "the mode change to " + mode_name(t.mode))) {
        mode_ = t.mode;
        t.phase = Task::Phase::kRun;
        last_setpoint_ = kNever;
      } else {
        return;
      }
      if (t.kind == Task::Kind::kFollow) {
        // The diver has lost_after_s from here (arming and the mode change
        // do not count); the sticks move depth and heading, so the targets
        // reached before are no longer where the vehicle is.
        servo_.start(now_);
        depth_setpoint_.reset();
        heading_setpoint_.reset();
      }
    }
    if (t.needs_arm && !armed_) {
      const std::string why = recent_reason();
      return finish(failed("the autopilot disarmed" + (why.empty() ? "" : ": " + why)));
    }
    if (now_ > t.deadline) return finish(failed(timeout_reason(t)));
    const bool resend = now_ - last_setpoint_ >= kSetpointPeriod;
    if (resend) last_setpoint_ = now_;
    switch (t.kind) {
      case Task::Kind::kDepth:
        if (resend) send_depth_target(t.target_depth);
        if (settled(t, std::abs(depth_ - t.target_depth) <= c_.depth_tolerance)) {
          depth_setpoint_ = t.target_depth;
          return finish(t.limit_reason.empty() ? done() : failed(t.limit_reason));
        }
        return;
      case Task::Kind::kHeading: {
        const double err = angle_diff(t.target_heading, heading_);
        if (c_.turn_with == MavlinkConfig::TurnWith::kStick) {
          sticks_.r = static_cast<std::int16_t>(std::clamp(err * 20.0, -1000.0, 1000.0));
        } else if (resend) {
          send_heading_target(t.target_heading);
        }
        if (settled(t, std::abs(err) <= c_.heading_tolerance)) {
          heading_setpoint_ = t.target_heading;
          return finish(done());
        }
        return;
      }
      case Task::Kind::kPosition: {
        const auto [wx, wy] = t.waypoints[t.waypoint];
        const double z = t.set_depth ? t.target_depth : depth_setpoint_.value_or(depth_);
        if (resend) send_position_target(wx, wy, z);
        const bool last = t.waypoint + 1 == t.waypoints.size();
        const double dist = std::hypot(wx - x_, wy - y_);
        if (!last) {
          if (dist <= 2.0 * c_.position_tolerance) {
            ++t.waypoint;
            last_setpoint_ = kNever;
          }
          return;
        }
        const bool depth_ok = !t.set_depth || std::abs(depth_ - t.target_depth) <= c_.depth_tolerance;
        if (settled(t, dist <= c_.position_tolerance && depth_ok)) {
          if (t.set_depth) depth_setpoint_ = t.target_depth;
          return finish(done());
        }
        return;
      }
      case Task::Kind::kTimed:
        sticks_.x = t.stick_x;
        sticks_.y = t.stick_y;
        if (!has_position()) {
          x_ += t.dir_x * c_.calibrated_speed * dt;
          y_ += t.dir_y * c_.calibrated_speed * dt;
        }
        t.elapsed += dt;
        if (t.elapsed >= t.duration) return finish(done());
        return;
      case Task::Kind::kHold:
      case Task::Kind::kPhoto:
        t.elapsed += dt;
        if (t.elapsed >= t.duration) return finish(done());
        return;
      case Task::Kind::kFollow: {
        const FollowServo::Output o = servo_.update(now_);
        if (o.lost) return finish(failed("lost the diver: no hand seen for " + number(c_.follow.lost_after_s) + " s"));
        // Rates as stick fractions (send_manual keeps them within max_thrust);
        // ArduSub's z is 500 at rest, above 500 up.
        const FollowSetpoint& sp = o.setpoint;
        const double surge = std::clamp(sp.surge / c_.calibrated_speed * c_.timed_thrust, -c_.max_thrust, c_.max_thrust);
        sticks_.x = static_cast<std::int16_t>(std::lround(surge * 1000.0));
        sticks_.z = static_cast<std::int16_t>(
            500 - std::lround(std::clamp(sp.heave / c_.stick_climb_rate, -1.0, 1.0) * 500.0));
        sticks_.r = static_cast<std::int16_t>(std::lround(std::clamp(sp.yaw_rate / c_.stick_yaw_rate, -1.0, 1.0) * 1000.0));
        if (!has_position()) {  // dead reckoning, as the timed moves: that stick, that speed
          const double h = heading_ * kPi / 180.0, v = surge / c_.timed_thrust * c_.calibrated_speed;
          x_ += v * std::cos(h) * dt;
          y_ += v * std::sin(h) * dt;
        }
        t.elapsed += dt;
        if (!t.forever && t.elapsed >= t.duration) return finish(done());
        return;
      }
    }
  }

  std::string timeout_reason(const Task& t) const {
    const std::string in = " within " + number(std::round(t.deadline - t.started)) + " s";
    switch (t.kind) {
      case Task::Kind::kDepth:
        return "did not reach " + meters(t.target_depth) + in + " (at " + meters(depth_) + ")";
      case Task::Kind::kHeading:
        return "did not reach heading " + number(std::round(t.target_heading)) + " deg" + in + " (at " +
               number(std::round(heading_)) + " deg)";
      case Task::Kind::kPosition: {
        const auto [wx, wy] = t.waypoints[t.waypoint];
        return "did not reach (" + number(std::round(wx * 10) / 10) + ", " + number(std::round(wy * 10) / 10) + ")" + in +
               " (" + meters(std::hypot(wx - x_, wy - y_)) + " away)";
      }
      default: return "did not finish" + in;
    }
  }

  void run_lights() {
    if (lights_.empty() || !heard_ || lost_) return;
    if (light_until_ > now_) return;
    const auto [pwm, seconds] = lights_.front();
    lights_.pop_front();
    send_command(mv::mav::kCmdDoSetServo, static_cast<float>(c_.lights.channel), static_cast<float>(pwm));
    light_until_ = now_ + seconds;
  }

  MavlinkConfig c_;
  std::unique_ptr<mv::Link> link_;
  mv::Encoder encoder_;
  mv::Parser parser_;
  std::vector<AdapterLog> log_;
  double now_ = 0.0;
  double last_heartbeat_ = kNever, last_manual_ = kNever, last_setpoint_ = kNever, last_heading_hold_ = kNever;
  bool send_failing_ = false, receive_failing_ = false, wrong_type_logged_ = false, silence_logged_ = false;

  // The autopilot, as its messages say.
  bool heard_ = false, lost_ = false, armed_ = false;
  std::uint32_t mode_ = 0;
  std::uint8_t system_status_ = 0;
  double last_vehicle_heartbeat_ = kNever, last_depth_ = kNever, position_time_ = kNever;
  double x_ = 0, y_ = 0, depth_ = 0, heading_ = 0, battery_ = 1.0;
  std::deque<Text> texts_;
  std::map<std::uint16_t, Ack> acks_;

  // What we command.
  std::optional<Task> task_;
  Progress last_ = done();
  Sticks sticks_;
  std::optional<double> depth_setpoint_, heading_setpoint_;  // the last target reached
  double hold_depth_ = 0, hold_until_ = kNever;
  Location home_;  // RETURN: where the program began
  int snapshots_ = 0;
  double interval_s_ = 0, interval_timer_s_ = 0;
  std::deque<std::pair<int, double>> lights_;  // (pwm, seconds)
  double light_until_ = kNever;
  FollowServo servo_{c_.follow};
};

}  // namespace

Status check_mavlink_config(const MavlinkConfig& c) {
  auto positive = [](double v, const char* key, const char* unit) -> Status {
    if (!(v > 0) || !std::isfinite(v)) return Error{std::string("mavlink: ") + key + " must be > 0" + unit + ", got " + number(v)};
    return Status::Ok();
  };
  AFEIS_CHECK(positive(c.heartbeat_timeout_s, "heartbeat_timeout_s", " s"));
  AFEIS_CHECK(positive(c.ack_timeout_s, "ack_timeout_s", " s"));
  AFEIS_CHECK(positive(c.depth_tolerance, "depth_tolerance", " m"));
  AFEIS_CHECK(positive(c.heading_tolerance, "heading_tolerance", " deg"));
  AFEIS_CHECK(positive(c.position_tolerance, "position_tolerance", " m"));
  AFEIS_CHECK(positive(c.calibrated_speed, "calibrated_speed", " m/s"));
  AFEIS_CHECK(positive(c.vertical_speed, "vertical_speed", " m/s"));
  AFEIS_CHECK(positive(c.horizontal_speed, "horizontal_speed", " m/s"));
  AFEIS_CHECK(positive(c.yaw_rate, "yaw_rate", " deg/s"));
  AFEIS_CHECK(positive(c.command_timeout_factor, "command_timeout_factor", ""));
  AFEIS_CHECK(positive(c.max_depth, "max_depth", " m"));
  AFEIS_CHECK(positive(c.max_distance, "max_distance", " m"));
  AFEIS_CHECK(positive(c.photo_s, "photo_s", " s"));
  AFEIS_CHECK(positive(c.position_timeout_s, "position_timeout_s", " s"));
  AFEIS_CHECK(positive(c.stick_yaw_rate, "stick_yaw_rate", " deg/s"));
  AFEIS_CHECK(positive(c.stick_climb_rate, "stick_climb_rate", " m/s"));
  if (auto st = check_follow_config(c.follow); !st.ok()) return Error{"mavlink: " + st.message()};
  if (!(c.settle_s >= 0)) return Error{"mavlink: settle_s must be >= 0 s, got " + number(c.settle_s)};
  if (!(c.max_thrust > 0 && c.max_thrust <= 1)) return Error{"mavlink: max_thrust must be in (0, 1], got " + number(c.max_thrust)};
  if (!(c.timed_thrust > 0 && c.timed_thrust <= c.max_thrust)) {
    return Error{"mavlink: timed_thrust must be in (0, max_thrust " + number(c.max_thrust) + "], got " + number(c.timed_thrust)};
  }
  if (c.sysid == c.target_sysid) {
    return Error{"mavlink: sysid " + std::to_string(c.sysid) + " is the autopilot's target_sysid; a ground station needs its own"};
  }
  if (c.lights.channel < 0 || c.lights.channel > 32) {
    return Error{"mavlink: lights.channel must be 0 (no lights) or a servo output 1..32, got " + std::to_string(c.lights.channel)};
  }
  for (int pwm : {c.lights.on_pwm, c.lights.off_pwm}) {
    if (pwm < 800 || pwm > 2200) return Error{"mavlink: lights PWM must be in [800, 2200] us, got " + std::to_string(pwm)};
  }
  for (const auto& [name, loc] : c.locations) {
    if (name.empty()) return Error{"mavlink: a location has no name"};
    if (!std::isfinite(loc.x) || !std::isfinite(loc.y) || !(loc.depth >= 0 && loc.depth <= c.max_depth)) {
      return Error{"mavlink: location " + name + " must have finite x, y and a depth in [0, " + number(c.max_depth) + "]"};
    }
  }
  return Status::Ok();
}

Result<std::unique_ptr<Adapter>> make_mavlink(MavlinkConfig config) {
  AFEIS_CHECK(check_mavlink_config(config));
  AFEIS_TRY(link, mv::open_link(config.link));
  return std::unique_ptr<Adapter>(std::make_unique<MavlinkVehicle>(std::move(config), std::move(*link)));
}

}  // namespace afeis::vehicle
