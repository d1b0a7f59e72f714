#!/usr/bin/env bash
# Runs yawscan-jitter and cyclictest (rt-tests) one after the other with the same interval,
# priority and duration, and prints both plus the ratio of the averages and maxima. Report
# only: timings on a shared, non-RT machine mean little alone, hence the side-by-side.
# Usage: jitter_vs_cyclictest.sh BUILD_DIR [SECONDS] [PRIORITY]
set -euo pipefail
build=${1:?build dir}
secs=${2:-10}
prio=${3:-80}
loops=$((secs * 1000))
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), kernel $(uname -r)"
echo "date: $(date -u +%Y-%m-%d)"
y=$("$build/tools/bench/yawscan-jitter" --duration "$secs" --interval-us 1000 --priority "$prio" --json)
echo "yawscan-jitter: $y"
c=$(cyclictest --mlockall --priority="$prio" --interval=1000 --loops="$loops" --quiet 2>&1 | grep '^T:')
echo "cyclictest:     $c"
python3 - "$y" "$c" <<'PY'
import json, re, sys
y = json.loads(sys.argv[1])
m = re.search(r"Min:\s*(\d+).*Avg:\s*(\d+)\s+Max:\s*(\d+)", sys.argv[2])
cmin, cavg, cmax = map(float, m.groups())
print(f"| yawscan-jitter | {y['min_us']:.0f} | {y['avg_us']:.0f} | {y['p99_us']:.0f} | {y['max_us']:.0f} |")
print(f"| cyclictest     | {cmin:.0f} | {cavg:.0f} | n/a | {cmax:.0f} |")
print(f"ratio avg {y['avg_us']/max(cavg,1):.2f}, ratio max {y['max_us']/max(cmax,1):.2f}")
PY
