# deploy/all-in-one.yaml — every service on one host: the synthetic diver in
# front of a synthetic camera, the interpreter, one simulated vehicle (sim-1)
# and the console. `afeis demo` starts this set; by hand:
#
#   afeis launch deploy/all-in-one.yaml [--domain N] [--log-level debug]
#
# Run it from the source tree: the paths below are relative to the working
# directory. Ctrl-C stops every service (SIGINT, then SIGKILL after 5 s).
# The format is in docs/launch.md.

domain: 0                  # DDS domain of every `run:` service; --domain overrides
# profiles: deploy/afeis-profiles.xml   # the services' default already
# log_level: info                       # error | warn | info | debug

# A service that keeps failing is restarted at most 5 times in any 60 s, then
# given up on (logged; the others go on; afeis launch then exits 3); an afeis
# service that exits 2 (a bad flag or file) is given up on at once.
restart_limit: {restarts: 5, within: 60}

services:
  # First, so that it sees everything from the start.
  # The web console too: http://127.0.0.1:8080/ (docs/web-console.md).
  - name: console
    run: [console, --http, "127.0.0.1:8080"]

  # Publishes its capabilities (transient local) for the interpreter to check against.
  - name: vehicle-sim-1
    run: [vehicle, --config, deploy/config/vehicle-sim.yaml]
    after: [console]
    restart: on-failure     # it journals program ids: a restart never reruns a program

  # Survives a restart without losing what the diver defined (its journal).
  - name: interpreter
    run: [interpreter, --config, deploy/config/interpreter.yaml]
    after: [vehicle-sim-1]
    restart: on-failure

  # The synthetic camera: the synthetic diver signing the paper's worked
  # example. `after` orders the starts only; the script itself waits until
  # the interpreter reads gesture/frames and gesture/vocabulary (wait_for in
  # its config).
  - name: recognizer
    run: [recognizer, --config, deploy/config/recognizer.yaml]
    after: [interpreter]
    restart: on-failure
