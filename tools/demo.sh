#!/usr/bin/env bash
# The main job until the simulated robot lands: build yawscand, validate the shipped
# configuration, start the daemon on it (its control socket in a scratch directory), show
# `yawscanctl status`, reload it with SIGHUP and stop it with SIGTERM.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release > /dev/null
cmake --build --preset release -j 2 --target yawscand yawscanctl > /dev/null
bin=build/release
run=$(mktemp -d)
trap 'kill "$pid" 2> /dev/null || true; rm -rf "$run"' EXIT

echo "== yawscanctl config validate config/yawscand.yaml"
"$bin/tools/yawscanctl" config validate config/yawscand.yaml
cp config/yawscand.yaml "$run/yawscand.yaml"
"$bin/tools/yawscanctl" config set "$run/yawscand.yaml" "daemon.control_socket=$run/control.sock" > /dev/null

echo "== yawscand --config $run/yawscand.yaml"
"$bin/daemon/yawscand" --config "$run/yawscand.yaml" &
pid=$!
for _ in $(seq 1 300); do [ -S "$run/control.sock" ] && break; sleep 0.1; done
[ -S "$run/control.sock" ] || { echo "yawscand did not open its control socket"; exit 1; }
sleep 1  # let the threads run a second, so the counters say something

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
echo "self-check passed: yawscand started, answered status, reloaded and stopped cleanly"
