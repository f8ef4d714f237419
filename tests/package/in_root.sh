#!/usr/bin/env bash
# The part of package_test.sh inside the clean root, run by it in private
# mount, network and pid namespaces: a copy-on-write view of $ROOT (its
# writes on a tmpfs), /proc, /dev, /dev/shm (Fast DDS's shared memory) and a
# loopback-only network. Installs $DEB with apt (no network: every dependency
# must be in the root already), then checks the installed files alone
# ($SOURCE and $BUILD are not in the root).
set -euo pipefail

say() { echo "package_test: $*"; }
fail() { echo "package_test: FAILED: $*" >&2; exit 1; }
# show FILE MESSAGE: FILE on stderr, then fails with MESSAGE.
show() { cat "$1" >&2; fail "$2"; }

mount --make-rprivate /
view=$(mktemp -d)
mount -t tmpfs -o size=2G tmpfs "$view"
mkdir "$view/upper" "$view/work" "$view/root"
mount -t overlay overlay -o "lowerdir=$ROOT,upperdir=$view/upper,workdir=$view/work" "$view/root"
r=$view/root
mount -t proc proc "$r/proc"
mount --bind /dev "$r/dev"
mount -t tmpfs -o mode=1777 tmpfs "$r/dev/shm"
mount -t devpts -o newinstance,ptmxmode=0666 devpts "$r/dev/pts"
mount -t tmpfs tmpfs "$r/tmp"
mount -t tmpfs tmpfs "$r/run"
ip link set lo up
cp "$DEB" "$r/tmp/"
log=$r/tmp
in_root() { chroot "$r" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root "$@"; }

say "apt install ./$(basename "$DEB") (offline, no network here: every dependency must already be in the root)"
in_root sh -c "DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends /tmp/$(basename "$DEB")" \
  >"$log/apt.log" 2>&1 || show "$log/apt.log" "apt could not install the package"
for tree in "$SOURCE" "$BUILD"; do
  [[ ! -e "$r$tree" ]] || fail "$tree is in the root"
done
in_root getent passwd afeis >/dev/null || fail "postinst made no afeis user"
in_root id -nG afeis | grep -qw video || fail "postinst did not put the afeis user in the video group"

# A generous limit (the demo takes about 40 s): this machine may be busy.
say "afeis demo --headless, from /"
in_root sh -c "cd / && afeis demo --headless --timeout 300 --report /tmp/report.json" >"$log/demo.log" 2>&1 ||
  show "$log/demo.log" "afeis demo failed"
grep -q "OK: the vehicle did exactly what the diver signed." "$log/demo.log" || show "$log/demo.log" "no OK"
grep -q '"ok":true' "$log/report.json" || show "$log/report.json" "the report is not ok"
grep -q "keymaps /usr/share/afeis/keymaps/paper" "$log/demo.log" ||
  show "$log/demo.log" "the demo did not use the installed keymaps"

say "afeis security init (the installed script and the openssl command)"
in_root afeis security init /tmp/security >"$log/security.log" 2>&1 || show "$log/security.log" "afeis security init failed"
[[ -s $log/security/governance.p7s ]] || show "$log/security.log" "afeis security init made no governance.p7s"

say "systemd-analyze verify (the root's systemd)"
units=$(cd "$r/lib/systemd/system" && ls afeis*.service afeis*.target | sed 's/^afeis@\.service$/afeis@vehicle-1.service/')
units=$(echo $units)
in_root sh -c "cd /lib/systemd/system && systemd-analyze verify --man=no --generators=no $units" >"$log/verify.log" 2>&1 ||
  show "$log/verify.log" "systemd-analyze verify failed"
[[ ! -s $log/verify.log ]] || show "$log/verify.log" "systemd-analyze verify warned"
say "verified: $units"

# Each afeis service unit's command as systemd would run it: its user, its
# working directory, its environment (Environment=, then afeis.env), the
# state directory made for it; each must become ready ("ready on domain")
# and stop cleanly on SIGTERM, systemd's stop signal. The shipped configs'
# relative paths resolve in the working directory, so this is where a wrong
# one shows. The recognizer's camera (bluerov:5600) needs the recommended
# GStreamer plugins, not installed here: not started.
mkdir -p "$r/var/lib/afeis"
in_root chown afeis:afeis /var/lib/afeis
pids=()
for unit in afeis-interpreter.service afeis@vehicle-1.service afeis-console.service; do
  file=$r/lib/systemd/system/${unit/@vehicle-1/@}
  instance=${unit#*@}
  instance=${instance%.service}
  field() { sed -n "s/^$1=//p" "$file"; }
  env=(PATH=/usr/bin:/bin)
  for e in $(field Environment) $(grep -v '^#' "$r/etc/afeis/afeis.env" | grep = || true); do env+=("$e"); done
  cmd=$(field ExecStart | sed "s/%i/$instance/g")
  for e in "${env[@]}"; do cmd=${cmd//\$\{${e%%=*}\}/${e#*=}}; done
  [[ $(field User) == afeis ]] || fail "$unit: not User=afeis"
  chroot --userspec=afeis:afeis "$r" /usr/bin/env -i "${env[@]}" sh -c "cd $(field WorkingDirectory) && exec $cmd" \
    >"$log/$unit.log" 2>&1 &
  pids+=("$!:$unit")
done
for entry in "${pids[@]}"; do
  pid=${entry%%:*} unit=${entry#*:}
  for ((i = 0; i < 300; i++)); do   # up to 30 s
    grep -q "ready on domain" "$log/$unit.log" && break
    kill -0 "$pid" 2>/dev/null || show "$log/$unit.log" "$unit exited before it was ready"
    sleep 0.1
  done
  grep -q "ready on domain" "$log/$unit.log" || show "$log/$unit.log" "$unit not ready within 30 s"
done
for entry in "${pids[@]}"; do kill -TERM "${entry%%:*}"; done
for entry in "${pids[@]}"; do
  pid=${entry%%:*} unit=${entry#*:}
  wait "$pid" || show "$log/$unit.log" "$unit exited with $? on SIGTERM"
  grep -q "stopped" "$log/$unit.log" || show "$log/$unit.log" "$unit did not say it stopped"
done
say "ready and stopped as systemd runs them: afeis-interpreter, afeis@vehicle-1, afeis-console"
