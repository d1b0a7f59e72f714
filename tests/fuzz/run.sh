#!/usr/bin/env bash
# Runs every libFuzzer target for SECONDS each (default 20) from its seed corpus, with a fixed
# seed; a crash, leak or sanitizer report fails the run. Usage: run.sh FUZZ_BUILD_DIR [SECONDS];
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
status=0
for target in $targets; do
  bin="$build/tests/fuzz/${target}_fuzz"
  work=$(mktemp -d)
  cp -r "$here/corpus/$target/." "$work/"
  echo "fuzz: $target for ${secs}s"
  if ! "$bin" -seed=1 -max_total_time="$secs" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
       -print_final_stats=1 "$work" > "$work.log" 2>&1; then
    echo "FAIL: ${target}_fuzz"; tail -40 "$work.log"; status=1
  else
    grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE" "$work.log" | tail -2
  fi
  rm -rf "$work" "$work.log"
done
exit $status
