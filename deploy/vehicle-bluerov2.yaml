# deploy/vehicle-bluerov2.yaml — deploy/vehicle.yaml for a BlueROV2 (or any
# ArduSub vehicle behind BlueOS) on its companion computer: the recognizer on
# the vehicle's H.264 camera (RTP on UDP 5600), the interpreter, and the
# vehicle service with the MAVLink adapter, which BlueOS's MAVLink router
# reaches on UDP 14550 (BlueOS: Vehicle > Endpoints, a UDP client to
# 127.0.0.1:14550). The console runs topside (deploy/topside.yaml).
#
#   afeis launch deploy/vehicle-bluerov2.yaml
#
# README.md, "Put it on a BlueROV2", has the steps; docs/mavlink.md the
# ArduSub parameters to set.

domain: 0                  # must match the topside's
log_level: info

# As in deploy/vehicle.yaml: discovery through this computer's own server
# (server 0, below) and the topside's (server 1) over the tether.
env:
  ROS_DISCOVERY_SERVER: "127.0.0.1:11811;192.168.2.1:11811"

restart_limit: {restarts: 5, within: 60}

services:
  - name: discovery
    exec: [fastdds, discovery, -i, "0", -l, 127.0.0.1, -p, "11811"]
    restart: always

  - name: vehicle
    run: [vehicle, --config, deploy/config/vehicle-mavlink.yaml, --id, bluerov-1]
    after: [discovery]
    restart: on-failure     # journalled program ids: a restart never reruns a program

  - name: interpreter
    run: [interpreter, --config, deploy/config/interpreter.yaml]
    after: [vehicle]
    restart: on-failure

  # The BlueROV2's camera: BlueOS streams H.264 over RTP to UDP 5600. The
  # recognizer also takes the SNAPSHOT photos from it: each one the vehicle
  # asks for on vehicle/snapshots is saved as /var/lib/afeis/photos/bluerov-1-NNNN.jpg.
  - name: recognizer
    run: [recognizer, --config, deploy/config/recognizer-camera.yaml, --camera, "bluerov:5600",
          --snapshot-dir, /var/lib/afeis/photos]
    after: [interpreter]
    restart: on-failure
