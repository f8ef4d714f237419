# deploy/vehicle.yaml — on the vehicle's computer: the recognizer on the real
# camera, the interpreter, and the vehicle service with this robot's adapter.
# The console runs topside (deploy/topside.yaml).
#
#   afeis launch deploy/vehicle.yaml
#
# Paths are relative to the working directory (the source tree, or installed
# /usr/share/afeis). At boot, installed from the Debian package, the same
# services run as systemd units: afeis-vehicle.target (docs/deploy.md).

domain: 0                  # must match the topside's
log_level: info            # error | warn | info | debug

# DDS discovery: every service here is a client of two Fast DDS discovery
# servers, this computer's own (server 0, the `discovery` entry below) and the
# topside's (server 1, deploy/topside.yaml) across the tether. Through the
# first the vehicle's services find each other without the tether (a service
# restarted while the tether is cut still finds the others); through the
# second the console finds them (docs/tether.md). 192.168.2.1 is the topside
# computer's address on a BlueROV2 tether; change it to yours. Where the
# tether passes multicast, delete these two lines and the `discovery` entry.
# A robot on another DDS cannot find services that use these servers
# (docs/vehicle-contract.md, "Discovery").
env:
  ROS_DISCOVERY_SERVER: "127.0.0.1:11811;192.168.2.1:11811"

# A service that keeps failing is restarted at most 5 times in any 60 s, then
# given up on (logged; the others go on; afeis launch then exits 3); an afeis
# service that exits 2 (a bad flag or file) is given up on at once.
restart_limit: {restarts: 5, within: 60}

services:
  # Server id 0 (the first address above), for this computer only.
  - name: discovery
    exec: [fastdds, discovery, -i, "0", -l, 127.0.0.1, -p, "11811"]
    restart: always         # the services depend on it; it is never meant to exit

  # This robot's adapter, named in its config (this build hosts `sim` and
  # `mavlink`; a BlueROV2: deploy/vehicle-bluerov2.yaml;
  # vehicle_adapters/README.md adds one). The adapter's faults show as
  # MODE_FAULT in vehicle/status; the service exits non-zero only when it
  # cannot start. A robot that speaks the IDL topics itself
  # (docs/vehicle-contract.md) takes the place of this entry.
  - name: vehicle
    run: [vehicle, --config, deploy/config/vehicle.yaml]
    after: [discovery]
    restart: on-failure     # journalled program ids: a restart never reruns a program

  - name: interpreter
    run: [interpreter, --config, deploy/config/interpreter.yaml]
    after: [vehicle]
    restart: on-failure     # keeps functions, variables and keymap across restarts

  # The real camera (bluerov:5600 for BlueROV2's H.264 stream, or v4l2:/dev/video0).
  - name: recognizer
    run: [recognizer, --config, deploy/config/recognizer-camera.yaml]
    after: [interpreter]
    restart: on-failure
