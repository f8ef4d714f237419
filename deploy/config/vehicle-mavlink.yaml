# afeis vehicle --config deploy/config/vehicle-mavlink.yaml
# An ArduSub autopilot (BlueROV2 and every ArduSub vehicle) over MAVLink v2.
# Every key is shown with its default; flags on the command line win
# (--id, --link, --state-dir). docs/mavlink.md maps every command to the
# messages it sends and says how the adapter knows it is done.
id: bluerov-1
adapter: mavlink
# state_dir: /var/lib/afeis  # the program journal (default $AFEIS_STATE_DIR,
                             # else ~/.local/state/afeis)
status_period_s: 0.2         # vehicle/status rate [s]
max_program_age_s: 30        # a program delivered later than this is refused [s]
# FOLLOW (docs/follow.md): the glove's box on gesture/frames kept centred and
# at a set height. follow_camera: the recognizer's source_id to follow
# (default: the first camera heard).
# follow_camera: camera-1
follow:
  target_height: 0.25        # box height to keep, share of the image height (about 0.9 m away)
  yaw_gain: 60               # [deg/s] per unit of horizontal error (-1 left edge, +1 right edge)
  heave_gain: 0.4            # [m/s] per unit of vertical error (-1 top, +1 bottom)
  surge_gain: 0.8            # [m/s] per unit of size error (target - height) / target
  dead_band: 0.05            # errors within this command nothing on their axis
  max_yaw_rate: 30           # [deg/s]
  max_heave: 0.3             # [m/s]
  max_surge: 0.4             # [m/s], ahead and back
  coast_s: 0.5               # the last setpoint kept this long after the hand is gone, then hold [s]
  lost_after_s: 3            # no hand this long: hold, and FOLLOW fails "lost the diver" [s]
mavlink:
  # udp-listen:HOST:PORT (BlueOS sends MAVLink to the companion's UDP 14550),
  # udp-connect:HOST:PORT, tcp:HOST:PORT (ArduPilot SITL: tcp:127.0.0.1:5760),
  # serial:DEVICE[:BAUD] (a Pixhawk: serial:/dev/ttyACM0:115200).
  link: udp-listen:0.0.0.0:14550
  sysid: 255                 # ours: must be ArduSub's MAV_GCS_SYSID for its GCS failsafe
  compid: 190
  target_sysid: 1            # the autopilot
  target_compid: 1
  signing:
    # key_file: /etc/afeis/mavlink.key  # 64 hex digits, the key set on the autopilot;
                                        # absent: nothing is signed. Keep it 0600.
    link_id: 1
    require: true            # with a key: drop unsigned and wrongly signed frames
  heartbeat_timeout_s: 3     # the autopilot's HEARTBEAT missing this long is a fault [s]
  ack_timeout_s: 3           # arm / mode change: COMMAND_ACK within this, one resend [s]
  depth_tolerance: 0.1       # UP, DOWN, SURFACE are done within this of the target [m]
  heading_tolerance: 3       # TURN_* [deg]
  position_tolerance: 0.3    # position targets [m]
  settle_s: 0.5              # ... and stay within it this long [s]
  max_thrust: 0.5            # no MANUAL_CONTROL axis beyond this fraction of full stick
  timed_thrust: 0.3          # moves without a position estimate: this stick fraction ...
  calibrated_speed: 0.25     # ... moves the vehicle this fast (measure it in the pool) [m/s]
  vertical_speed: 0.5        # nominal speeds, for the command timeouts [m/s]
  horizontal_speed: 0.5      # [m/s]
  yaw_rate: 30               # [deg/s]
  command_timeout_factor: 3  # a command fails after factor * nominal time + 10 s
  max_depth: 100             # DOWN never below this [m]
  max_distance: 50           # FORWARD ... RIGHT, CIRCLE radius [m]
  photo_s: 0.5               # one SNAPSHOT [s]
  position_timeout_s: 2      # LOCAL_POSITION_NED older than this: no position estimate [s]
  stick_yaw_rate: 90         # FOLLOW flies by stick: a full r stick's yaw rate [deg/s] (measure yours)
  stick_climb_rate: 0.5      # and a full z stick's climb rate, ArduSub's PILOT_SPEED [m/s]
  position: auto             # auto: use a DVL/USBL estimate when there is one; off: never
  turn_with: attitude_target # attitude_target (SET_ATTITUDE_TARGET) | stick (MANUAL_CONTROL yaw)
  abort_action: hold         # ABORT: hold (neutral, ALT_HOLD at the current depth) | disarm
  stop_action: hold          # the service stops: hold | disarm; then ArduSub's failsafes act
  request_streams: true      # ask the autopilot for the telemetry rates the adapter needs
  lights:
    channel: 0               # servo output driving the lights (0: no light feedback)
    on_pwm: 1900
    off_pwm: 1100
  locations: {}              # GOTO targets in the autopilot's local frame (needs a position estimate):
  #  LOC1: {x: 10, y: 0, depth: 2}   # x north, y east of the EKF origin [m], depth [m]
  #  LOC2: {x: 0, y: 10, depth: 5}
