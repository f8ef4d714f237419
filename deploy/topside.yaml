# deploy/topside.yaml — on the tether computer: the console, and the Fast DDS
# discovery server through which the console and the vehicle's services find
# each other across the tether (deploy/vehicle.yaml, ROS_DISCOVERY_SERVER).
#
#   afeis launch deploy/topside.yaml
#
# Paths are relative to the working directory.

domain: 0                  # must match the vehicle's

# A service that keeps failing is restarted at most 5 times in any 60 s, then
# given up on (logged; the others go on; afeis launch then exits 3); an afeis
# service that exits 2 (a bad flag or file) is given up on at once.
restart_limit: {restarts: 5, within: 60}

services:
  # Server id 1 (the vehicle's own is 0: deploy/vehicle.yaml lists both), on
  # every interface, UDP port 11811. `fastdds` comes with Fast DDS
  # (deploy/install-deps.sh); it is looked up on PATH.
  - name: discovery
    exec: [fastdds, discovery, -i, "1", -l, 0.0.0.0, -p, "11811"]
    restart: always         # the link depends on it; it is never meant to exit

  # The text view in this launch's output, and the web console: open
  # http://127.0.0.1:8080/ on this computer. For a tablet on the boat's own
  # network use that network's address of this computer (never a network you
  # do not control: without --token-file the page has no login;
  # deploy/topside-secure.yaml has a token and HTTPS); add --allow-abort for its ABORT
  # button (docs/web-console.md).
  - name: console
    run: [console, --http, "127.0.0.1:8080"]
    after: [discovery]
    env:
      ROS_DISCOVERY_SERVER: ";127.0.0.1:11811"   # the server above, as server 1

  # Every dive on record (docs/recording.md): every topic to one MCAP file,
  # the folder made beforehand. Uncomment to record; `afeis record info FILE`
  # afterwards, or open the file in Foxglove.
  # - name: record
  #   run: [record, --out, dives/dive.mcap]
  #   after: [discovery]
  #   env:
  #     ROS_DISCOVERY_SERVER: ";127.0.0.1:11811"
