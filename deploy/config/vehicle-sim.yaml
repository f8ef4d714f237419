# afeis vehicle --config deploy/config/vehicle-sim.yaml
# The simulated vehicle. Every key is optional; flags on the command line win.
id: sim-1                    # vehicle_id; programs for it or for '*' run here
adapter: sim
# state_dir: /var/lib/afeis  # the program journal (default $AFEIS_STATE_DIR,
                             # else ~/.local/state/afeis)
status_period_s: 0.2         # vehicle/status rate [s] (deadline 1 s in the profiles)
max_program_age_s: 30        # a program delivered later than this is refused [s]
sim:
  speed: 0.5                 # horizontal [m/s]
  vertical_speed: 0.3        # [m/s]
  yaw_rate: 30               # [deg/s]
  max_depth: 100             # [m]
  max_distance: 100          # FORWARD ... RIGHT maximum [m]
  time_scale: 1              # simulated seconds per second
