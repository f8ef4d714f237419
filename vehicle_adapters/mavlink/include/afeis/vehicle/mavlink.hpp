// The MAVLink adapter: drives an ArduSub autopilot (BlueROV2 and every
// ArduSub vehicle) over a MAVLink v2 link. docs/mavlink.md has the mapping of
// every command to the messages it sends and how it knows it is done;
// deploy/config/vehicle-mavlink.yaml documents every setting.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "afeis/mavlink/codec.hpp"
#include "afeis/mavlink/link.hpp"
#include "afeis/vehicle/adapter.hpp"

namespace afeis::vehicle {

struct MavlinkConfig {
  mavlink::LinkSpec link{mavlink::LinkSpec::Kind::kUdpListen, "0.0.0.0", 14550, "", 115200};
  std::uint8_t sysid = 255;          // ours: ArduSub's MAV_GCS_SYSID
  std::uint8_t compid = 190;         // MAV_COMP_ID_MISSIONPLANNER
  std::uint8_t target_sysid = 1;     // the autopilot
  std::uint8_t target_compid = 1;
  std::optional<mavlink::SigningKey> signing_key;  // sign what we send
  std::uint8_t signing_link_id = 1;
  bool signing_require = true;       // with a key: drop unsigned or wrongly signed frames

  double heartbeat_timeout_s = 3.0;  // no HEARTBEAT for this long: a fault [s]
  double ack_timeout_s = 3.0;        // arm and mode changes: COMMAND_ACK within [s]
  double depth_tolerance = 0.1;      // [m]
  double heading_tolerance = 3.0;    // [deg]
  double position_tolerance = 0.3;   // [m]
  double settle_s = 0.5;             // within tolerance this long: done [s]
  double max_thrust = 0.5;           // MANUAL_CONTROL axes never beyond this fraction of full stick [0, 1]
  double timed_thrust = 0.3;         // dead-reckoned moves: this stick fraction ...
  double calibrated_speed = 0.25;    // ... moves the vehicle this fast [m/s]
  double vertical_speed = 0.5;       // nominal, for timeouts [m/s]
  double horizontal_speed = 0.5;     // nominal, position targets, for timeouts [m/s]
  double yaw_rate = 30.0;            // nominal, for timeouts [deg/s]
  double command_timeout_factor = 3.0;  // a command fails after factor * nominal time + 10 s
  double max_depth = 100.0;          // [m]
  double max_distance = 50.0;        // FORWARD ... RIGHT, CIRCLE radius limit [m]
  double photo_s = 0.5;              // one SNAPSHOT [s]
  double position_timeout_s = 2.0;   // a LOCAL_POSITION_NED older than this: no position estimate [s]
  bool use_position = true;          // false: never use a position estimate (always dead reckoning)
  enum class TurnWith { kAttitudeTarget, kStick };
  TurnWith turn_with = TurnWith::kAttitudeTarget;  // SET_ATTITUDE_TARGET, or MANUAL_CONTROL r on the heading error
  enum class Action { kHold, kDisarm };
  Action abort_action = Action::kHold;  // ABORT: hold depth, or disarm
  Action stop_action = Action::kHold;   // the service stops: hold depth, or disarm
  bool request_streams = true;       // ask for the telemetry rates we need (SET_MESSAGE_INTERVAL)
  struct Lights {
    int channel = 0;                 // servo output of the lights; 0: no lights
    int on_pwm = 1900;
    int off_pwm = 1100;
  } lights;
  std::map<std::string, Location> locations;  // GOTO targets, in the autopilot's local frame (x north, y east)
  FollowConfig follow;               // FOLLOW's servo (docs/follow.md)
  // FOLLOW flies by stick in ALT_HOLD: the servo's rates become stick
  // fractions through these (surge through timed_thrust / calibrated_speed).
  double stick_yaw_rate = 90.0;      // the yaw rate of a full r stick [deg/s] (the fake ArduSub's; measure yours)
  double stick_climb_rate = 0.5;     // the climb rate of a full z stick: ArduSub's PILOT_SPEED [m/s]
};

// Ranges and relations (timed_thrust <= max_thrust, ...). The error names the
// key as the YAML file has it: "mavlink: max_thrust must be in (0, 1], got 2".
Status check_mavlink_config(const MavlinkConfig& config);

// Opens the link (errors: the link's) and returns the adapter. It speaks
// only from step() and stop(), never blocks, and when destroyed sends neutral
// sticks and its stop_action.
Result<std::unique_ptr<Adapter>> make_mavlink(MavlinkConfig config);

}  // namespace afeis::vehicle
