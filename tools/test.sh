#!/usr/bin/env bash
# The whole test suite, as CI runs it (README line 2): formatting, then per preset
#   release  build with -Werror, every test (unit, pipeline, HIL, service-file checks)
#   asan     ASan+UBSan build of the tests and the programs they run, every test
#   tsan     TSan build, the pipeline and HIL tests
#   fuzz     clang libFuzzer targets, each run for YAWSCAN_FUZZ_SECONDS (default 10)
#   aarch64  cross build of yawscan_core and its tests, run under qemu-user
# and ends with one line "tests: N passed, M failed". Stages: YAWSCAN_STAGES="release asan".
set -uo pipefail
cd "$(dirname "$0")/.."
export YAWSCAN_WERROR=1
stages=${YAWSCAN_STAGES:-"format release asan tsan fuzz aarch64"}
jobs=${YAWSCAN_JOBS:-2}            # compiler processes
test_jobs=${YAWSCAN_TEST_JOBS:-3}  # tests at once: the HIL tests mostly wait on the simulators
passed=0
failed=0
failures=()
started=$(date +%s)

note() { printf '\n=== %s (%ds)\n' "$*" "$(( $(date +%s) - started ))"; }

# Runs ctest for a preset and adds its counts.
run_ctest() {
  local preset=$1; shift
  local log
  log=$(mktemp)
  ctest --preset "$preset" -j "${CTEST_JOBS:-$test_jobs}" "$@" 2>&1 | tee "$log" | grep -E "tests passed|Failed|\*\*\*|Timeout" || true
  local line total bad
  line=$(grep -E "tests passed, [0-9]+ tests failed out of [0-9]+" "$log" | tail -1)
  if [ -z "$line" ]; then
    failed=$((failed + 1)); failures+=("$preset: ctest ran no tests")
  else
    bad=$(sed -E 's/.* ([0-9]+) tests failed out of ([0-9]+).*/\1/' <<<"$line")
    total=$(sed -E 's/.* ([0-9]+) tests failed out of ([0-9]+).*/\2/' <<<"$line")
    passed=$((passed + total - bad)); failed=$((failed + bad))
    [ "$bad" -eq 0 ] || failures+=("$preset: $bad of $total tests failed")
  fi
  rm -f "$log"
}

build() {
  local preset=$1; shift
  if cmake --preset "$preset" > "build-$preset.log" 2>&1 &&
     cmake --build --preset "$preset" -j "$jobs" "$@" >> "build-$preset.log" 2>&1; then
    rm -f "build-$preset.log"
    return 0
  fi
  tail -60 "build-$preset.log"
  failed=$((failed + 1)); failures+=("$preset: build failed (build-$preset.log)")
  return 1
}

check() {  # a check that is not a ctest run: counted as one test
  local name=$1; shift
  if "$@"; then passed=$((passed + 1)); else failed=$((failed + 1)); failures+=("$name"); fi
}

for stage in $stages; do
  case $stage in
    format)
      note "format: clang-format --dry-run"
      check "clang-format" clang-format --dry-run -Werror $(git ls-files '*.cpp' '*.hpp')
      ;;
    release)
      note "release: build everything and run every test"
      build release && run_ctest release
      ;;
    asan)
      note "asan: build the tests (and what they run) and run every test"
      build asan --target yawscan_tests_unit yawscan_tests_pipeline yawscan_tests_hil yawscand &&
        run_ctest asan
      ;;
    tsan)
      note "tsan: build and run the pipeline and HIL tests"
      build tsan --target yawscan_tests_pipeline yawscan_tests_hil &&
        CTEST_JOBS=$jobs run_ctest tsan -L "pipeline|hil"  # TSan is slow: no more than the cores
      ;;
    fuzz)
      note "fuzz: libFuzzer targets"
      # shellcheck disable=SC2046  # one word per target
      build fuzz --target $(tests/fuzz/run.sh --list) \
        && check "fuzz" tests/fuzz/run.sh build/fuzz "${YAWSCAN_FUZZ_SECONDS:-10}"
      ;;
    aarch64)
      note "aarch64: cross build of yawscan_core and its tests, run under qemu-aarch64"
      build aarch64 && check "aarch64 binaries" bash -c 'file build/aarch64/tests/unit/core_unit_tests | grep -q "ARM aarch64"' \
        && run_ctest aarch64
      ;;
    *) echo "unknown stage $stage"; failed=$((failed + 1)); failures+=("unknown stage $stage") ;;
  esac
done

note "done"
for f in "${failures[@]}"; do echo "FAILED: $f"; done
echo "tests: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
