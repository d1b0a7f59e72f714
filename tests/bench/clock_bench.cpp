// Google Benchmark for the clock estimators in core/: DeviceClock (the scanDrive's counter, per
// 1 kHz frame) and, for scale, ScanClock (per LMS telegram). Results go to BENCHMARKS.md.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "yawscan/core/device_clock.hpp"
#include "yawscan/core/scan_clock.hpp"

namespace yawscan::core {
namespace {

// Reception delays drawn up front (1 ms uniform jitter, 1 % of 5-20 ms) so that the loop times
// the estimator, not the random number generator.
std::vector<std::int64_t> delays(std::size_t n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::int64_t> out(n);
  for (auto& d : out) {
    d = 50'000 + static_cast<std::int64_t>(u(rng) * 1e6);
    if (u(rng) < 0.01) d += 5'000'000 + static_cast<std::int64_t>(u(rng) * 15e6);
  }
  return out;
}

void BM_DeviceClockUpdate(benchmark::State& state) {
  DeviceClockConfig config;
  config.window = static_cast<std::size_t>(state.range(0));
  DeviceClock clock(config);
  const std::vector<std::int64_t> delay = delays(1 << 16);
  std::int64_t i = 0;
  for (auto _ : state) {
    const std::int64_t device_us = i * 1000;  // wraps the 32-bit counter after 71.6 min
    const std::int64_t truth_ns = 1'234'567'800'000 + device_us * 1000 + device_us / 10'000;
    const DeviceTime t =
        clock.update(static_cast<std::uint32_t>(device_us),
                     MonoTime{Nanos{truth_ns + delay[static_cast<std::size_t>(i) & 0xFFFF]}});
    benchmark::DoNotOptimize(t);
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DeviceClockUpdate)->Arg(2000)->Arg(8000);

void BM_ScanClockUpdate(benchmark::State& state) {
  ScanClock clock;
  const std::vector<std::int64_t> delay = delays(1 << 16);
  std::int64_t i = 0;
  for (auto _ : state) {
    const std::int64_t truth_ns = 5'000'000'000 + i * 13'333'333;
    const ScanTime t =
        clock.update(MonoTime{Nanos{truth_ns + delay[static_cast<std::size_t>(i) & 0xFFFF] / 4}});
    benchmark::DoNotOptimize(t);
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ScanClockUpdate);

}  // namespace
}  // namespace yawscan::core

BENCHMARK_MAIN();
