// Google Benchmark for the real-time hand-offs: SPSC ring push+pop, RtLog record, and a
// cross-thread ring transfer. Results go to BENCHMARKS.md.
#include <benchmark/benchmark.h>

#include <thread>

#include "yawscan/daemon/rt/log_drain.hpp"
#include "yawscan/daemon/rt/rt_log.hpp"
#include "yawscan/daemon/rt/spsc_ring.hpp"

namespace yawscan::daemon {
namespace {

struct Beam {  // about the size of a per-beam sample the assembler will pass on
  std::int64_t t_ns;
  float r, theta, phi, intensity;
  std::uint32_t line, index;
};

void BM_RingPushPopSameThread(benchmark::State& state) {
  SpscRing<Beam> ring(1024);
  Beam b{}, out{};
  for (auto _ : state) {
    ring.try_push(b);
    ring.try_pop(out);
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RingPushPopSameThread);

void BM_RingTransferAcrossThreads(benchmark::State& state) {
  constexpr std::int64_t kItems = 1 << 20;
  for (auto _ : state) {
    SpscRing<Beam> ring(static_cast<std::size_t>(state.range(0)));
    std::thread consumer([&] {
      Beam out{};
      for (std::int64_t n = 0; n < kItems;) {
        if (ring.try_pop(out)) ++n;
      }
    });
    Beam b{};
    for (std::int64_t n = 0; n < kItems;) {
      b.t_ns = n;
      if (ring.try_push(b)) ++n;
    }
    consumer.join();
  }
  state.SetItemsProcessed(state.iterations() * kItems);
}
BENCHMARK(BM_RingTransferAcrossThreads)
    ->Arg(256)
    ->Arg(4096)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_RtLogRecord(benchmark::State& state) {
  RtLog log(1 << 16);
  LogRecord r;
  for (auto _ : state) {
    log.log(core::MonoTime{}, config::LogLevel::kWarn, "overrun #{}: {} missed", 1u, 2u);
    log.ring().try_pop(r);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RtLogRecord);

void BM_LogRecordFormatting(benchmark::State& state) {  // the drain's side, off the RT path
  RtLog log(4);
  log.log(core::MonoTime{}, config::LogLevel::kWarn, "overrun #{}: {} missed, {:.1f} us", 1u, 2u,
          3.5);
  LogRecord r;
  log.ring().try_pop(r);
  for (auto _ : state) benchmark::DoNotOptimize(format_record(r));
}
BENCHMARK(BM_LogRecordFormatting);

}  // namespace
}  // namespace yawscan::daemon

BENCHMARK_MAIN();
