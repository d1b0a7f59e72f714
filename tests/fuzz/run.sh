#!/usr/bin/env bash
# Runs every libFuzzer target for SECONDS each (default 20) from its seed corpus, with a fixed
# seed, YAWSCAN_FUZZ_JOBS targets at once (default 2: one per core; each target is one process);
# a crash, leak or sanitizer report fails the run. Usage: run.sh FUZZ_BUILD_DIR [SECONDS];
# run.sh --list prints the targets' CMake names.
set -euo pipefail
targets="config control lms gpio can stream world cloud truth session carmen line_map"
if [ "${1:-}" = "--list" ]; then  # the CMake targets, for the build step
  for t in $targets; do printf '%s_fuzz ' "$t"; done
  echo
  exit 0
fi
build=${1:?fuzz build dir}
secs=${2:-20}
here=$(cd "$(dirname "$0")" && pwd)
jobs=${YAWSCAN_FUZZ_JOBS:-2}
logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT

# fuzz_one TARGET: its log in $logs/TARGET.log, its exit status in $logs/TARGET.rc.
fuzz_one() {
  local target=$1 bin="$build/tests/fuzz/${1}_fuzz" work rc=0
  work=$(mktemp -d)
  cp -r "$here/corpus/$target/." "$work/"
  "$bin" -seed=1 -max_total_time="$secs" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 "$work" > "$logs/$target.log" 2>&1 || rc=$?
  echo "$rc" > "$logs/$target.rc"
  rm -rf "$work"
}

for target in $targets; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  fuzz_one "$target" &
done
wait

status=0
for target in $targets; do  # reported in a fixed order, whichever finished first
  echo "fuzz: $target for ${secs}s"
  if [ "$(cat "$logs/$target.rc" 2>/dev/null || echo 1)" != 0 ]; then
    echo "FAIL: ${target}_fuzz"; tail -40 "$logs/$target.log"; status=1
  else
    grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE" "$logs/$target.log" | tail -2
  fi
done
exit $status
