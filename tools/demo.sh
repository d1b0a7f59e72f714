#!/usr/bin/env bash
# The main job: build yawscand, yawscanctl and yawscan-sim, validate the shipped configuration,
# then `yawscanctl demo` — the simulated robot scanning the office (or --world NAME) while it
# drives its route, the daemon receiving its lines, drive and base data, the results and the
# run's ground truth in ./yawscan-demo (or --out DIR). Arguments go to `yawscanctl demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release > /dev/null
cmake --build --preset release -j 2 --target yawscand yawscanctl yawscan-sim yawscan-sim-reconstruct > /dev/null
bin=build/release

echo "== yawscanctl config validate config/yawscand.yaml"
"$bin/tools/yawscanctl" config validate config/yawscand.yaml

echo "== yawscanctl demo $*"
"$bin/tools/yawscanctl" demo "$@"
