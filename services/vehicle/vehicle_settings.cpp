#include "vehicle_settings.hpp"

#include "afeis/common/config.hpp"
#include "afeis/common/journal.hpp"
#include "afeis/common/text_file.hpp"

#include <cctype>
#include "ids.hpp"
#include "vehicle_core.hpp"

namespace afeis::services {

namespace {

using vehicle::MavlinkConfig;

// One of `names` (YAML's words for an enum); the error lists them.
template <typename E>
Result<E> choice(const Config& c, const std::string& key, const std::vector<std::pair<std::string, E>>& names, E fallback) {
  std::string now;
  for (const auto& [n, v] : names) if (v == fallback) now = n;
  AFEIS_TRY(t, c.text(key, now));
  std::string known;
  for (const auto& [n, v] : names) {
    if (n == *t) return v;
    known += (known.empty() ? "" : ", ") + n;
  }
  return Error{c.where(key) + ": '" + *t + "' is not one of " + known};
}

// Numeric keys of one section, each in [lo, hi], over the defaults in *value.
struct Num {
  const char* key;
  double* value;
  double lo, hi;
};
Status read_numbers(const Config& c, const std::vector<Num>& keys) {
  for (const Num& n : keys) {
    AFEIS_TRY(v, c.number(n.key, n.lo, n.hi, *n.value));
    *n.value = *v;
  }
  return Status::Ok();
}

// The `mavlink:` section, over `m`'s defaults.
Status read_mavlink(const Config& c, MavlinkConfig& m) {
  AFEIS_CHECK(c.only({"link", "sysid", "compid", "target_sysid", "target_compid", "signing", "heartbeat_timeout_s",
                      "ack_timeout_s", "depth_tolerance", "heading_tolerance", "position_tolerance", "settle_s",
                      "max_thrust", "timed_thrust", "calibrated_speed", "vertical_speed", "horizontal_speed",
                      "yaw_rate", "command_timeout_factor", "max_depth", "max_distance", "photo_s",
                      "position_timeout_s", "stick_yaw_rate", "stick_climb_rate", "position", "turn_with",
                      "abort_action", "stop_action",
                      "request_streams", "lights", "locations"}));
  if (c.has("link")) {
    AFEIS_TRY(spec, c.text("link", ""));
    AFEIS_TRY(link, mavlink::parse_link_spec(*spec, c.where("link")));
    m.link = *link;
  }
  auto id = [&](const char* key, std::uint8_t& out, int lo) -> Status {
    AFEIS_TRY(v, c.integer(key, lo, 255, out));
    out = static_cast<std::uint8_t>(*v);
    return Status::Ok();
  };
  AFEIS_CHECK(id("sysid", m.sysid, 1));
  AFEIS_CHECK(id("compid", m.compid, 1));
  AFEIS_CHECK(id("target_sysid", m.target_sysid, 1));
  AFEIS_CHECK(id("target_compid", m.target_compid, 1));
  AFEIS_TRY(signing, c.section("signing"));
  AFEIS_CHECK(signing->only({"key_file", "link_id", "require"}));
  if (signing->has("key_file")) {
    AFEIS_TRY(path, signing->text("key_file", ""));
    AFEIS_TRY(text, read_text_file(*path, "signing key file"));
    std::string hex = *text;
    while (!hex.empty() && std::isspace(static_cast<unsigned char>(hex.back()))) hex.pop_back();
    AFEIS_TRY(key, mavlink::parse_signing_key(hex, *path));
    m.signing_key = *key;
  }
  AFEIS_TRY(link_id, signing->integer("link_id", 0, 255, m.signing_link_id));
  m.signing_link_id = static_cast<std::uint8_t>(*link_id);
  AFEIS_TRY(require, signing->flag("require", m.signing_require));
  m.signing_require = *require;
  AFEIS_CHECK(read_numbers(c, {{"heartbeat_timeout_s", &m.heartbeat_timeout_s, 0.5, 60},
                               {"ack_timeout_s", &m.ack_timeout_s, 0.1, 60},
                               {"depth_tolerance", &m.depth_tolerance, 0.01, 5},
                               {"heading_tolerance", &m.heading_tolerance, 0.1, 45},
                               {"position_tolerance", &m.position_tolerance, 0.01, 10},
                               {"settle_s", &m.settle_s, 0, 10},
                               {"max_thrust", &m.max_thrust, 0.01, 1},
                               {"timed_thrust", &m.timed_thrust, 0.01, 1},
                               {"calibrated_speed", &m.calibrated_speed, 0.01, 5},
                               {"vertical_speed", &m.vertical_speed, 0.01, 5},
                               {"horizontal_speed", &m.horizontal_speed, 0.01, 5},
                               {"yaw_rate", &m.yaw_rate, 0.1, 360},
                               {"command_timeout_factor", &m.command_timeout_factor, 1, 100},
                               {"max_depth", &m.max_depth, 0.1, 11000},
                               {"max_distance", &m.max_distance, 0.1, 10000},
                               {"photo_s", &m.photo_s, 0.01, 60},
                               {"position_timeout_s", &m.position_timeout_s, 0.1, 60},
                               {"stick_yaw_rate", &m.stick_yaw_rate, 1, 1000},
                               {"stick_climb_rate", &m.stick_climb_rate, 0.01, 5}}));
  AFEIS_TRY(position, choice<bool>(c, "position", {{"auto", true}, {"off", false}}, m.use_position));
  m.use_position = *position;
  using TW = MavlinkConfig::TurnWith;
  AFEIS_TRY(turn, choice<TW>(c, "turn_with", {{"attitude_target", TW::kAttitudeTarget}, {"stick", TW::kStick}}, m.turn_with));
  m.turn_with = *turn;
  using A = MavlinkConfig::Action;
  const std::vector<std::pair<std::string, A>> actions = {{"hold", A::kHold}, {"disarm", A::kDisarm}};
  AFEIS_TRY(abort_action, choice<A>(c, "abort_action", actions, m.abort_action));
  AFEIS_TRY(stop_action, choice<A>(c, "stop_action", actions, m.stop_action));
  m.abort_action = *abort_action;
  m.stop_action = *stop_action;
  AFEIS_TRY(streams, c.flag("request_streams", m.request_streams));
  m.request_streams = *streams;
  AFEIS_TRY(lights, c.section("lights"));
  AFEIS_CHECK(lights->only({"channel", "on_pwm", "off_pwm"}));
  AFEIS_TRY(channel, lights->integer("channel", 0, 32, m.lights.channel));
  AFEIS_TRY(on, lights->integer("on_pwm", 800, 2200, m.lights.on_pwm));
  AFEIS_TRY(off, lights->integer("off_pwm", 800, 2200, m.lights.off_pwm));
  m.lights = {static_cast<int>(*channel), static_cast<int>(*on), static_cast<int>(*off)};
  AFEIS_TRY(locations, c.section("locations"));
  for (const std::string& name : locations->keys()) {
    AFEIS_TRY(loc, locations->section(name));
    AFEIS_CHECK(loc->only({"x", "y", "depth"}));
    AFEIS_TRY(x, loc->number("x", -1e6, 1e6, 0));
    AFEIS_TRY(y, loc->number("y", -1e6, 1e6, 0));
    AFEIS_TRY(depth, loc->number("depth", 0, 11000, 0));
    m.locations[name] = {*x, *y, *depth};
  }
  return Status::Ok();
}

// The `follow:` section (FOLLOW's servo, docs/follow.md), over `f`'s defaults.
Status read_follow(const Config& c, vehicle::FollowConfig& f) {
  AFEIS_CHECK(c.only({"target_height", "yaw_gain", "heave_gain", "surge_gain", "dead_band", "max_yaw_rate",
                      "max_heave", "max_surge", "coast_s", "lost_after_s"}));
  AFEIS_CHECK(read_numbers(c, {{"target_height", &f.target_height, 0.01, 0.99},
                               {"yaw_gain", &f.yaw_gain, 0, 1000},
                               {"heave_gain", &f.heave_gain, 0, 100},
                               {"surge_gain", &f.surge_gain, 0, 100},
                               {"dead_band", &f.dead_band, 0, 0.49},
                               {"max_yaw_rate", &f.max_yaw_rate, 0.1, 360},
                               {"max_heave", &f.max_heave, 0.01, 5},
                               {"max_surge", &f.max_surge, 0.01, 5},
                               {"coast_s", &f.coast_s, 0, 60},
                               {"lost_after_s", &f.lost_after_s, 0.1, 600}}));
  // Between keys: "v.yaml:2: follow: coast_s must be ..." (where() ends with the section, the message starts with it).
  if (auto st = vehicle::check_follow_config(f); !st.ok()) {
    return Error{c.where() + st.message().substr(std::string("follow").size())};
  }
  return Status::Ok();
}

}  // namespace

Flags vehicle_flags() {
  Flags flags("afeis vehicle", "[--config FILE] [--adapter sim|mavlink] [--id NAME] [--link SPEC] [FLAGS]",
              "The vehicle service: hosts one adapter for one vehicle, publishes its vehicle/capabilities and "
              "vehicle/status (every 0.2 s, with deadline and liveliness), runs the programs on vehicle/programs "
              "addressed to it (or to all: '*') one after another, and acknowledges each on vehicle/acks. ABORT "
              "stops it at once. Program ids are journalled in the state directory: a restarted service never "
              "runs a program again. Adapters: sim (the simulated vehicle; deploy/config/vehicle-sim.yaml) and "
              "mavlink (an ArduSub autopilot, e.g. a BlueROV2, over MAVLink v2; deploy/config/vehicle-mavlink.yaml "
              "and docs/mavlink.md). A robot on another DDS speaks the topics itself: docs/vehicle-contract.md. FOLLOW follows the glove's box "
              "on gesture/frames (the camera --follow-camera names, else the first heard); the config's 'follow:' "
              "section tunes it (docs/follow.md).\n\n"
              "mavlink: keys of the config's 'mavlink:' section (defaults in deploy/config/vehicle-mavlink.yaml):\n"
              "  link                   udp-listen:HOST:PORT | udp-connect:HOST:PORT | tcp:HOST:PORT | serial:DEV[:BAUD]\n"
              "  sysid, compid          ours (255, 190: ArduSub's MAV_GCS_SYSID)\n"
              "  target_sysid, target_compid   the autopilot (1, 1)\n"
              "  signing.key_file, signing.link_id, signing.require   MAVLink v2 signing with a shared key\n"
              "  heartbeat_timeout_s    the autopilot's heartbeat missing this long is a fault (3 s)\n"
              "  ack_timeout_s          arm / mode change answered within (3 s)\n"
              "  depth_tolerance, heading_tolerance, position_tolerance, settle_s   when a command is done\n"
              "  max_thrust             stick fraction never exceeded (0.5)\n"
              "  timed_thrust, calibrated_speed   moves without a position estimate: dead reckoning\n"
              "  vertical_speed, horizontal_speed, yaw_rate, command_timeout_factor   command timeouts\n"
              "  max_depth, max_distance, photo_s   limits in the capabilities; one SNAPSHOT\n"
              "  position, position_timeout_s   auto | off: use a DVL/USBL estimate (GOTO, RETURN, CIRCLE)\n"
              "  stick_yaw_rate, stick_climb_rate   FOLLOW: a full r stick's yaw rate, a full z stick's climb rate\n"
              "  turn_with              attitude_target | stick\n"
              "  abort_action, stop_action   hold | disarm\n"
              "  request_streams        ask for the telemetry rates needed\n"
              "  lights.channel, lights.on_pwm, lights.off_pwm   light flashes for the diver\n"
              "  locations.NAME.x/y/depth   GOTO targets in the autopilot's local frame");
  flags.value("config", "FILE",
              "YAML configuration (deploy/config/vehicle-sim.yaml and vehicle-mavlink.yaml document every key)")
      .value("id", "NAME", "the vehicle id (default: config 'id', else ADAPTER-1: sim-1, mavlink-1)")
      .value("adapter", "KIND", "the robot adapter: sim or mavlink (default: config 'adapter', else sim)")
      .value("state-dir", "DIR", "where the program journal lives (default: config 'state_dir', else " +
                                     default_state_dir() + ")")
      .value("follow-camera", "ID",
             "FOLLOW follows this camera's gesture/frames (its source_id; default: config 'follow_camera', else the "
             "first camera heard)")
      .value("time-scale", "X", "sim: simulated seconds per second (default: config sim.time_scale, else 1)")
      .value("link", "SPEC",
             "mavlink: the autopilot's link, udp-listen:HOST:PORT, udp-connect:HOST:PORT, tcp:HOST:PORT or "
             "serial:DEVICE[:BAUD] (default: config mavlink.link, else udp-listen:0.0.0.0:14550)")
      .toggle("fresh", "forget the program journal");
  return flags;
}

Result<VehicleSettings> read_vehicle_settings(const Flags& flags) {
  AFEIS_TRY(loaded, Config::load(flags.get("config").value_or("")));
  const Config& c = *loaded;
  AFEIS_CHECK(c.only({"id", "adapter", "state_dir", "status_period_s", "max_program_age_s", "follow_camera", "follow",
                      "sim", "mavlink"}));
  VehicleSettings s;
  AFEIS_TRY(id, c.text("id", ""));
  AFEIS_TRY(adapter, c.text("adapter", "sim"));
  AFEIS_TRY(state_dir, c.text("state_dir", default_state_dir()));
  AFEIS_TRY(period, c.number("status_period_s", 0.01, 0.9, 0.2));
  AFEIS_TRY(age, c.number("max_program_age_s", 0.1, 86400, 30));
  AFEIS_TRY(follow_camera, c.text("follow_camera", ""));
  AFEIS_TRY(follow, c.section("follow"));
  AFEIS_CHECK(read_follow(*follow, s.sim.follow));
  s.mavlink.follow = s.sim.follow;
  s.follow_camera = flags.get("follow-camera").value_or(*follow_camera);
  AFEIS_TRY(sim, c.section("sim"));
  AFEIS_CHECK(sim->only({"speed", "vertical_speed", "yaw_rate", "max_depth", "max_distance", "time_scale"}));
  AFEIS_TRY(speed, sim->number("speed", 0.01, 20, s.sim.speed));
  AFEIS_TRY(vertical, sim->number("vertical_speed", 0.01, 20, s.sim.vertical_speed));
  AFEIS_TRY(yaw, sim->number("yaw_rate", 0.1, 720, s.sim.yaw_rate));
  AFEIS_TRY(depth, sim->number("max_depth", 0.1, 11000, s.sim.max_depth));
  AFEIS_TRY(distance, sim->number("max_distance", 0.1, 100000, s.sim.max_distance));
  AFEIS_TRY(scale, sim->number("time_scale", 0.01, 1000, s.sim.time_scale));
  s.adapter = flags.get("adapter").value_or(*adapter);
  s.id = flags.get("id").value_or(id->empty() ? s.adapter + "-1" : *id);
  s.state_dir = flags.get("state-dir").value_or(*state_dir);
  s.fresh = flags.has("fresh");
  s.status_period_s = *period;
  s.max_program_age_s = *age;
  s.sim.speed = *speed;
  s.sim.vertical_speed = *vertical;
  s.sim.yaw_rate = *yaw;
  s.sim.max_depth = *depth;
  s.sim.max_distance = *distance;
  s.sim.time_scale = *scale;
  if (flags.has("time-scale")) {
    AFEIS_TRY(ts, flags.get_double("time-scale", 0.01, 1000));
    s.sim.time_scale = *ts;
  }
  AFEIS_TRY(mavlink, c.section("mavlink"));
  AFEIS_CHECK(read_mavlink(*mavlink, s.mavlink));
  if (flags.has("link")) {
    AFEIS_TRY(link, mavlink::parse_link_spec(*flags.get("link"), "--link"));
    s.mavlink.link = *link;
  }
  if (!s.follow_camera.empty()) {
    AFEIS_CHECK(check_id(s.follow_camera, flags.has("follow-camera") ? std::string("--follow-camera")
                                                                      : c.where("follow_camera")));
  }
  const std::string id_from = flags.has("id") ? std::string("--id") : c.where("id");
  if (s.id == kAllVehicles) return Error{id_from + ": '*' addresses every vehicle; a vehicle's own id is a name"};
  AFEIS_CHECK(check_id(s.id, id_from));
  // The adapter's own rules (relations between keys): named with the file they came from.
  if (auto st = check_adapter(s); !st.ok()) return Error{(flags.has("config") ? c.file() + ": " : "") + st.message()};
  return s;
}

}  // namespace afeis::services
