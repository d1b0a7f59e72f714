#!/usr/bin/env bash
# The whole test suite, as CI runs it (README line 2): formatting, then per preset
#   release  build with -Werror, every test (unit, pipeline, HIL, service-file checks)
#   kernel   tests/kernel (SocketCAN, libgpiod) in a qemu VM on Debian's kernel (tests/kernel/run.sh)
#   asan     clang ASan+UBSan build of the daemon, the pipeline and the HIL tests, which it runs
#   fuzz     the libFuzzer targets in the asan tree, each run for YAWSCAN_FUZZ_SECONDS (default 10)
#   tsan     TSan build, the pipeline and the HIL tests
#   aarch64  cross build of yawscan_core and its tests, run under qemu-user
# and ends with one line "tests: N passed, M failed". Stages: YAWSCAN_STAGES="release asan".
# The sanitizer stages drive their daemon with release's yawscanctl and simulators (brought up to
# date first): what runs sanitized is the daemon and what the test processes link.
set -uo pipefail
cd "$(dirname "$0")/.."
export YAWSCAN_WERROR=1
stages=${YAWSCAN_STAGES:-"format release kernel asan fuzz tsan aarch64"}
jobs=${YAWSCAN_JOBS:-2}            # compiler processes
test_jobs=${YAWSCAN_TEST_JOBS:-3}  # tests at once: the HIL tests mostly wait on the simulators
passed=0
failed=0
failures=()
started=$(date +%s)
tools="yawscanctl yawscan-sim yawscan-sim-lms yawscan-sim-reconstruct"  # what the HIL tests drive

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

# Runs tests/kernel in the VM and adds the counts of its gtest report; a VM that failed counts as
# one failure, a machine where qemu cannot run at all as nothing (run.sh says SKIPPED).
run_kernel_hil() {
  local rc=0 xml=build/release/kernel-hil/results.xml
  rm -f "$xml"
  tests/kernel/run.sh build/release > build-kernel.log 2>&1 || rc=$?
  grep -E "^\[ *(OK|FAILED|SKIPPED) *\]|kernel-hil:" build-kernel.log || true
  if [ -f "$xml" ]; then
    local total bad skipped
    total=$(grep -oE '<testsuites tests="[0-9]+"' "$xml" | grep -oE '[0-9]+')
    bad=$(grep -oE '<testsuites tests="[0-9]+" failures="[0-9]+"' "$xml" | sed -E 's/.*failures="([0-9]+)"/\1/')
    skipped=$(grep -c '<skipped' "$xml" || true)
    passed=$((passed + total - bad - skipped)); failed=$((failed + bad))
    [ "$bad" -eq 0 ] || failures+=("kernel: $bad of $total tests failed (build-kernel.log)")
    [ "$rc" -eq 0 ] || [ "$bad" -ne 0 ] || { failed=$((failed + 1)); failures+=("kernel: the VM failed (build-kernel.log)"); }
  elif grep -q SKIPPED build-kernel.log; then
    echo "kernel: skipped, qemu cannot run here"
  else
    tail -40 build-kernel.log
    failed=$((failed + 1)); failures+=("kernel: the VM failed before the tests (build-kernel.log)")
  fi
  [ "$rc" -ne 0 ] || rm -f build-kernel.log
}

# build PRESET NAME [cmake --build arguments]: its log, build-NAME.log, is kept only on failure
# (two stages building in one tree keep theirs apart).
build() {
  local preset=$1 log="build-$2.log"; shift 2
  if cmake --preset "$preset" > "$log" 2>&1 &&
     cmake --build --preset "$preset" -j "$jobs" "$@" >> "$log" 2>&1; then
    rm -f "$log"
    return 0
  fi
  tail -60 "$log"
  failed=$((failed + 1)); failures+=("$preset: build failed ($log)")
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
      build release release && run_ctest release
      ;;
    kernel)
      note "kernel: SocketCAN and libgpiod backends in a qemu VM on Debian's kernel"
      if [ -x build/release/tests/kernel/kernel_hil_tests ] || build release kernel-tests --target kernel_hil_tests; then
        run_kernel_hil
      fi
      ;;
    asan)
      note "asan: build and run the pipeline and HIL tests (clang, ASan+UBSan)"
      # shellcheck disable=SC2086  # one word per tool
      build release tools --target $tools &&
        build asan asan --target yawscan_tests_pipeline yawscan_tests_hil &&
        run_ctest asan -L "pipeline|hil"
      ;;
    tsan)
      note "tsan: build and run the pipeline and HIL tests"
      # shellcheck disable=SC2086  # one word per tool
      build release tools --target $tools &&
        build tsan tsan --target yawscan_tests_pipeline yawscan_tests_hil &&
        CTEST_JOBS=$jobs run_ctest tsan -L "pipeline|hil"  # TSan is slow: no more than the cores
      ;;
    fuzz)
      note "fuzz: libFuzzer targets (in the asan tree)"
      # shellcheck disable=SC2046  # one word per target
      build asan fuzz --target $(tests/fuzz/run.sh --list) \
        && check "fuzz" tests/fuzz/run.sh build/asan "${YAWSCAN_FUZZ_SECONDS:-10}"
      ;;
    aarch64)
      note "aarch64: cross build of yawscan_core and its tests, run under qemu-aarch64"
      build aarch64 aarch64 && check "aarch64 binaries" bash -c 'file build/aarch64/tests/unit/core_unit_tests | grep -q "ARM aarch64"' \
        && run_ctest aarch64
      ;;
    *) echo "unknown stage $stage"; failed=$((failed + 1)); failures+=("unknown stage $stage") ;;
  esac
done

note "done"
for f in "${failures[@]}"; do echo "FAILED: $f"; done
echo "tests: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
