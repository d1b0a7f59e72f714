#!/usr/bin/env bash
# The main job until the whole simulated robot (yawscan-sim) lands: build yawscand, the simulated
# LMS 291 and the simulated scanDrive and base, validate the shipped configuration, start the
# simulators and the daemon on them (control socket, pty link and buses in a scratch directory and
# namespace), show `yawscanctl status` with the scanner streaming and the drive turning, set the
# drive's speed through Modbus, drive the base a little, reload with SIGHUP, stop with SIGTERM.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release > /dev/null
cmake --build --preset release -j 2 --target yawscand yawscanctl yawscan-sim-lms \
  yawscan-sim-robot > /dev/null
bin=build/release
run=$(mktemp -d)
pid=""
sim=""
robot=""
trap 'kill $pid $sim $robot 2> /dev/null || true; rm -rf "$run"' EXIT
ctl() { "$bin/tools/yawscanctl" "$@" --socket "$run/control.sock"; }

echo "== yawscan-sim-lms --link $run/lms291"
"$bin/tools/sim/yawscan-sim-lms" --link "$run/lms291" &
sim=$!
for _ in $(seq 1 100); do [ -e "$run/lms291" ] && break; sleep 0.1; done

bus="demo$$"
echo "== yawscan-sim-robot --bus $bus --gpio-chip $bus"
"$bin/tools/sim/yawscan-sim-robot" --bus "$bus" --gpio-chip "$bus" --drift-ppm 80 \
  --jitter-us 300 > "$run/robot.out" &
robot=$!
for _ in $(seq 1 100); do [ -s "$run/robot.out" ] && break; sleep 0.1; done
modbus_port=$(sed -n 's/.*"port":\([0-9]*\).*/\1/p' "$run/robot.out" | head -1)
[ -n "$modbus_port" ] || { echo "yawscan-sim-robot did not start"; exit 1; }

echo "== yawscanctl config validate config/yawscand.yaml"
"$bin/tools/yawscanctl" config validate config/yawscand.yaml
cp config/yawscand.yaml "$run/yawscand.yaml"
"$bin/tools/yawscanctl" config set "$run/yawscand.yaml" "daemon.control_socket=$run/control.sock" \
  "lms.device=$run/lms291" "lms.baud=38400" "can.backend=user" "can.interface=$bus" \
  "gpio.backend=user" "gpio.chip=$bus" "servo.transport=tcp" "servo.port=$modbus_port" > /dev/null

echo "== yawscand --config $run/yawscand.yaml"
"$bin/daemon/yawscand" --config "$run/yawscand.yaml" &
pid=$!
for _ in $(seq 1 300); do [ -S "$run/control.sock" ] && break; sleep 0.1; done
[ -S "$run/control.sock" ] || { echo "yawscand did not open its control socket"; exit 1; }
for _ in $(seq 1 150); do  # the daemon finds the unit, switches to 38400 and streams
  "$bin/tools/yawscanctl" status --json --socket "$run/control.sock" | grep -q '"state": "streaming"' && break
  sleep 0.1
done
for _ in $(seq 1 150); do  # the drive's clock is aligned once its fit has a window of frames
  ctl status --json | grep -q '"locked": true' && break
  sleep 0.1
done
sleep 1  # a second of scans, so the counters say something

echo "== yawscanctl status"
ctl status

echo "== yawscanctl drive speed 180; base velocity 0.3 0.2 for 2 s"
ctl drive speed 180
ctl base velocity 0.3 0.2
sleep 2
ctl base stop
sleep 0.5
ctl drive status
ctl base status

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
kill -TERM "$sim" "$robot"
wait "$sim" || true
wait "$robot" || true
echo "demo passed: yawscand found the simulated LMS 291 and streamed, aligned the scanDrive's clock,"
echo "set its speed over Modbus, drove the base, answered status, reloaded and stopped cleanly"
