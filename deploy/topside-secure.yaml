# deploy/topside-secure.yaml — deploy/topside.yaml with DDS Security
# (docs/security.md): the console with the `console` identity. No discovery
# server: Fast DDS 2.9.1's discovery server does not work with security
# (docs/security.md, "Discovery"), so both hosts discover each other over
# the tether by multicast (or by initial peers in a copy of the profiles);
# no address to edit. Tested with deploy/vehicle-secure.yaml across a lossy,
# cut and slow link: `ctest -L tether` (docs/tether.md).
# For a tablet, issue the web console a certificate for this computer's
# address (`afeis security issue security --role web --name 192.168.2.1`)
# and give it to --tls below.
#
#   afeis launch deploy/topside-secure.yaml

domain: 0                  # must match the vehicle's
security: security         # the identity console
restart_limit: {restarts: 5, within: 60}

services:
  - name: console
    run: [console, --http, "127.0.0.1:8443", --tls, security/web/127.0.0.1,
          --token-file, security/web-token, --allow-abort]
