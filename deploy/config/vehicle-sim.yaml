# afeis vehicle --config deploy/config/vehicle-sim.yaml
# The simulated vehicle. Every key is optional; flags on the command line win.
id: sim-1                    # vehicle_id; programs for it or for '*' run here
adapter: sim
# state_dir: /var/lib/afeis  # the program journal (default $AFEIS_STATE_DIR,
                             # else ~/.local/state/afeis)
status_period_s: 0.2         # vehicle/status rate [s] (deadline 1 s in the profiles)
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
sim:
  speed: 0.5                 # horizontal [m/s]
  vertical_speed: 0.3        # [m/s]
  yaw_rate: 30               # [deg/s]
  max_depth: 100             # [m]
  max_distance: 100          # FORWARD ... RIGHT maximum [m]
  time_scale: 1              # simulated seconds per second
