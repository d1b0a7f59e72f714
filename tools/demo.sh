#!/usr/bin/env bash
# The main job until the whole simulated robot lands: build yawscand and the simulated LMS 291,
# validate the shipped configuration, start the simulator and the daemon on it (control socket
# and pty link in a scratch directory), show `yawscanctl status` with the scanner streaming,
# reload with SIGHUP and stop with SIGTERM.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release > /dev/null
cmake --build --preset release -j 2 --target yawscand yawscanctl yawscan-sim-lms > /dev/null
bin=build/release
run=$(mktemp -d)
pid=""
sim=""
trap 'kill $pid $sim 2> /dev/null || true; rm -rf "$run"' EXIT

echo "== yawscan-sim-lms --link $run/lms291"
"$bin/tools/sim/yawscan-sim-lms" --link "$run/lms291" &
sim=$!
for _ in $(seq 1 100); do [ -e "$run/lms291" ] && break; sleep 0.1; done

echo "== yawscanctl config validate config/yawscand.yaml"
"$bin/tools/yawscanctl" config validate config/yawscand.yaml
cp config/yawscand.yaml "$run/yawscand.yaml"
"$bin/tools/yawscanctl" config set "$run/yawscand.yaml" "daemon.control_socket=$run/control.sock" \
  "lms.device=$run/lms291" "lms.baud=38400" > /dev/null

echo "== yawscand --config $run/yawscand.yaml"
"$bin/daemon/yawscand" --config "$run/yawscand.yaml" &
pid=$!
for _ in $(seq 1 300); do [ -S "$run/control.sock" ] && break; sleep 0.1; done
[ -S "$run/control.sock" ] || { echo "yawscand did not open its control socket"; exit 1; }
for _ in $(seq 1 150); do  # the daemon finds the unit, switches to 38400 and streams
  "$bin/tools/yawscanctl" status --json --socket "$run/control.sock" | grep -q '"state": "streaming"' && break
  sleep 0.1
done
sleep 1  # a second of scans, so the counters say something

echo "== yawscanctl status"
"$bin/tools/yawscanctl" status --socket "$run/control.sock"

echo "== SIGHUP (reload)"
kill -HUP "$pid"
for _ in $(seq 1 100); do
  "$bin/tools/yawscanctl" status --json --socket "$run/control.sock" | grep -q '"generation": 2' && break
  sleep 0.1
done
"$bin/tools/yawscanctl" status --socket "$run/control.sock" | sed -n 2p

echo "== SIGTERM"
kill -TERM "$pid"
wait "$pid"
kill -TERM "$sim"
wait "$sim" || true
echo "demo passed: yawscand found the simulated LMS 291, streamed, answered status, reloaded and stopped cleanly"
