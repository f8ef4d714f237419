# deploy/vehicle-secure.yaml — deploy/vehicle.yaml with DDS Security
# (docs/security.md). Copy to this computer's security/ only
# identity_ca/cert.pem, permissions_ca/cert.pem, governance.p7s and
# identities/{vehicle-1,interpreter,camera-1}/ (never the CA keys), then:
#
#   afeis launch deploy/vehicle-secure.yaml
#
# The topside runs deploy/topside-secure.yaml. No discovery server (it does
# not work with security in Fast DDS 2.9.1, docs/security.md): the hosts find
# each other by multicast over the tether, so there is no address to edit
# here (a tether that drops multicast needs initial peers: docs/security.md,
# "Discovery"). Announcements also go to this computer's loopback: with the
# tether cut the services here still find each other. `ctest -L tether` runs
# this file and the topside's across a lossy, cut and slow link
# (docs/tether.md).

domain: 0                  # must match the topside's
security: security         # the identities vehicle-1, interpreter, camera-1
restart_limit: {restarts: 5, within: 60}

services:
  - name: vehicle
    run: [vehicle, --config, deploy/config/vehicle.yaml]
    restart: on-failure     # journalled program ids: a restart never reruns a program
  - name: interpreter
    run: [interpreter, --config, deploy/config/interpreter.yaml]
    after: [vehicle]
    restart: on-failure     # keeps functions, variables and keymap across restarts
  - name: recognizer
    run: [recognizer, --config, deploy/config/recognizer-camera.yaml]
    after: [interpreter]
    restart: on-failure
