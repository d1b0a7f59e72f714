// yawscan-jitter: runs the daemon's PeriodicLoop (clock_nanosleep, absolute deadlines) on a
// thread set up exactly as a hard-timed pipeline thread, and reports the wake-up latency
// (min/avg/max/p50/p99/p99.9) in the units cyclictest uses (µs). Report only; see BENCHMARKS.md.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdio>
#include <thread>

#include "yawscan/core/latency_histogram.hpp"
#include "yawscan/daemon/rt/clock.hpp"
#include "yawscan/daemon/rt/periodic_loop.hpp"
#include "yawscan/daemon/rt/thread_setup.hpp"

int main(int argc, char** argv) {
  using namespace yawscan;
  CLI::App app{"yawscan-jitter: wake-up latency of the daemon's periodic loop"};
  double seconds = 10;
  int period_us = 1000;
  int priority = 80;
  int cpu = -1;
  bool json = false;
  bool lock = true;
  app.add_option("-d,--duration", seconds, "seconds to run")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 86400.0));
  app.add_option("-i,--interval-us", period_us, "loop period in µs")
      ->capture_default_str()
      ->check(CLI::Range(50, 1000000));
  app.add_option("-p,--priority", priority, "SCHED_FIFO priority (0: normal scheduling)")
      ->capture_default_str()
      ->check(CLI::Range(0, 99));
  app.add_option("-a,--affinity", cpu, "pin to this CPU (-1: any)")->capture_default_str();
  app.add_flag("--json", json, "print one JSON object");
  app.add_flag("!--no-mlock", lock, "do not lock memory");
  CLI11_PARSE(app, argc, argv);

  config::MemoryConfig memory;
  memory.lock = lock;
  memory.prefault_heap_mib = 0;
  const daemon::MemorySetupResult mem = daemon::setup_memory(memory);

  config::ThreadSpec spec;
  spec.policy = priority > 0 ? config::SchedPolicy::kFifo : config::SchedPolicy::kOther;
  spec.priority = priority > 0 ? priority : 1;
  if (cpu >= 0) spec.cpus = {cpu};
  spec.period_us = period_us;

  core::LatencyHistogram histogram(core::Nanos{1000}, 100000);  // 1 µs bins up to 100 ms
  daemon::ThreadSetupResult setup;
  std::uint64_t overruns = 0;
  std::thread worker([&] {
    setup = daemon::apply_thread_spec("jitter", spec, 256 * 1024);
    daemon::PeriodicLoop loop(std::chrono::microseconds(period_us), &histogram);
    std::atomic<bool> stop{false};
    const core::MonoTime end = daemon::mono_now() + std::chrono::duration_cast<core::Nanos>(
                                                        std::chrono::duration<double>(seconds));
    loop.run(stop, [&](core::MonoTime now) {
      if (now >= end) stop.store(true, std::memory_order_relaxed);
    });
    overruns = loop.counters().overruns.load();
  });
  worker.join();

  const core::LatencySummary s = histogram.summary();
  auto us = [](core::Nanos n) { return static_cast<double>(n.count()) / 1000.0; };
  if (json) {
    nlohmann::json j = {{"cycles", s.count},
                        {"interval_us", period_us},
                        {"priority", setup.realtime ? priority : 0},
                        {"realtime", setup.realtime},
                        {"sched_error", setup.sched_error},
                        {"memory_locked", mem.locked},
                        {"min_us", us(s.min)},
                        {"avg_us", us(s.avg)},
                        {"max_us", us(s.max)},
                        {"p50_us", us(s.p50)},
                        {"p99_us", us(s.p99)},
                        {"p999_us", us(s.p999)},
                        {"overruns", overruns},
                        {"overflow", s.overflow}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf(
        "T: 0 P:%d I:%d C:%8llu Min:%7.1f Avg:%7.1f Max:%8.1f P50:%6.1f P99:%7.1f P99.9:%8.1f  "
        "(us)%s\n",
        setup.realtime ? priority : 0, period_us, static_cast<unsigned long long>(s.count),
        us(s.min), us(s.avg), us(s.max), us(s.p50), us(s.p99), us(s.p999),
        setup.realtime ? "" : "  [SCHED_FIFO refused: normal scheduling]");
  }
  return 0;
}
