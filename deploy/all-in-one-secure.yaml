# deploy/all-in-one-secure.yaml — deploy/all-in-one.yaml with DDS Security
# (docs/security.md): every service authenticates with its own identity in
# security/, may publish and subscribe only what its role allows, and
# programs, acks and state are encrypted. Make the material once:
#
#   afeis security init security
#   afeis launch deploy/all-in-one-secure.yaml
#
# The web console serves HTTPS with security/web/127.0.0.1 (trust
# security/web_ca/cert.pem in the browser) and asks for the token in
# security/web-token before an ABORT. Paths are relative to the working
# directory: run it from the source tree.

domain: 0
security: security         # every `run:` service gets --security security; --security overrides
restart_limit: {restarts: 5, within: 60}

services:
  - name: console
    run: [console, --http, "127.0.0.1:8443", --tls, security/web/127.0.0.1,
          --token-file, security/web-token, --allow-abort]
  - name: vehicle-sim-1
    run: [vehicle, --config, deploy/config/vehicle-sim.yaml]
    after: [console]
    restart: on-failure     # it journals program ids: a restart never reruns a program
  - name: interpreter
    run: [interpreter, --config, deploy/config/interpreter.yaml]
    after: [vehicle-sim-1]
    restart: on-failure
  - name: recognizer
    run: [recognizer, --config, deploy/config/recognizer.yaml]
    after: [interpreter]
    restart: on-failure
