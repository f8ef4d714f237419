# The all-in-one set with the MAVLink vehicle on the fake ArduSub instead of
# the simulator: `afeis demo --launch tests/peers/mavlink/demo-fake-ardusub.yaml
# --depth-tolerance 0.15` runs the paper's worked example (or --script TASK)
# from the synthetic camera through the recognizer and the interpreter to
# `afeis vehicle --adapter mavlink`, which drives the fake autopilot over TCP
# 15760 (one such demo at a time on a host; mavlink_demo_test gives each task
# its own port in a copy of this file). Run from the source tree.

domain: 0
restart_limit: {restarts: 5, within: 60}

services:
  # The autopilot: node-mavlink, a 4-DOF BlueROV2 with ArduSub's modes.
  - name: fake-ardusub
    exec: [node, tests/peers/mavlink/fake_ardusub.mjs, --tcp, "15760", --position]

  - name: vehicle
    run: [vehicle, --config, tests/peers/mavlink/vehicle-fake.yaml]
    after: [fake-ardusub]

  - name: interpreter
    run: [interpreter, --config, deploy/config/interpreter.yaml]
    after: [vehicle]

  - name: recognizer
    run: [recognizer, --config, deploy/config/recognizer.yaml]
    after: [interpreter]
