// PeriodicLoop (see header).
#include "yawscan/daemon/rt/periodic_loop.hpp"

#include <cerrno>
#include <ctime>

#include "yawscan/daemon/rt/clock.hpp"

namespace yawscan::daemon {

core::MonoTime PeriodicLoop::start() { return mono_now() + period_; }

core::MonoTime PeriodicLoop::wait_until(core::MonoTime deadline) {
  const timespec ts = to_timespec(deadline);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
  const core::MonoTime woke = mono_now();
  const core::Nanos latency = woke - deadline;
  const std::int64_t ns = latency.count();
  counters_.last_latency_ns.store(ns, std::memory_order_relaxed);
  counters_.sum_latency_ns.fetch_add(ns, std::memory_order_relaxed);
  if (ns > counters_.max_latency_ns.load(std::memory_order_relaxed)) {
    counters_.max_latency_ns.store(ns, std::memory_order_relaxed);
  }
  if (histogram_ != nullptr) histogram_->record(latency);
  return woke;
}

core::MonoTime PeriodicLoop::next_deadline(core::MonoTime deadline) {
  counters_.cycles.fetch_add(1, std::memory_order_relaxed);
  core::MonoTime next = deadline + period_;
  const core::MonoTime now = mono_now();
  if (now > next) {
    // Overran: skip every deadline already in the past and resume on the period grid.
    const auto behind = (now - next) / period_ + 1;
    counters_.overruns.fetch_add(1, std::memory_order_relaxed);
    counters_.missed.fetch_add(static_cast<std::uint64_t>(behind), std::memory_order_relaxed);
    next += behind * period_;
  }
  return next;
}

}  // namespace yawscan::daemon
