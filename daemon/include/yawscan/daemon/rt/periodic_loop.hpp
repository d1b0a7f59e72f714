// A periodic loop on clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME): absolute deadlines, so
// the period does not drift; wake-up latency is measured each cycle; a cycle that ends past its
// next deadline is an overrun and the missed deadlines are skipped (no catch-up burst). With a
// doorbell the loop also steps as soon as it rings (between deadlines, which stay on the grid).
#pragma once

#include <atomic>
#include <cstdint>

#include "yawscan/core/latency_histogram.hpp"
#include "yawscan/core/time.hpp"
#include "yawscan/daemon/rt/clock.hpp"
#include "yawscan/daemon/rt/doorbell.hpp"

namespace yawscan::daemon {

// Updated by the loop's thread, readable from any thread (relaxed atomics).
struct LoopCounters {
  std::atomic<std::uint64_t> cycles{0};    // also the thread's heartbeat
  std::atomic<std::uint64_t> overruns{0};  // cycles that ended after the next deadline
  std::atomic<std::uint64_t> missed{0};    // deadlines skipped because of overruns
  std::atomic<std::int64_t> last_latency_ns{0};
  std::atomic<std::int64_t> max_latency_ns{0};
  std::atomic<std::int64_t> sum_latency_ns{0};
  std::atomic<std::uint64_t> rung{0};  // steps run early because the doorbell rang
};

class PeriodicLoop {
 public:
  // `histogram`, if given, is fed every wake-up latency (owned by the caller, used only by
  // the loop's thread while it runs).
  explicit PeriodicLoop(core::Nanos period, core::LatencyHistogram* histogram = nullptr,
                        Doorbell* doorbell = nullptr)
      : period_(period), histogram_(histogram), doorbell_(doorbell) {}

  // Runs `step(now)` once per period until `stop` is set; returns after the cycle that saw it.
  template <class Step>
  void run(const std::atomic<bool>& stop, Step&& step) {
    core::MonoTime deadline = start();
    while (!stop.load(std::memory_order_acquire)) {
      if (doorbell_ != nullptr && doorbell_->wait_until(deadline)) {
        counters_.rung.fetch_add(1, std::memory_order_relaxed);
        step(mono_now());  // rung: step now, the deadline stays
        continue;
      }
      const core::MonoTime woke = wait_until(deadline);
      step(woke);
      deadline = next_deadline(deadline);
    }
  }

  LoopCounters& counters() { return counters_; }
  const LoopCounters& counters() const { return counters_; }
  core::Nanos period() const { return period_; }

 private:
  core::MonoTime start();
  core::MonoTime wait_until(core::MonoTime deadline);     // records the wake-up latency
  core::MonoTime next_deadline(core::MonoTime deadline);  // counts overruns, skips missed

  core::Nanos period_;
  core::LatencyHistogram* histogram_;
  Doorbell* doorbell_;
  LoopCounters counters_;
};

}  // namespace yawscan::daemon
