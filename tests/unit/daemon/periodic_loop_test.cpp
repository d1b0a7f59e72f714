#include "yawscan/daemon/rt/periodic_loop.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "yawscan/daemon/rt/clock.hpp"

namespace yawscan::daemon {
namespace {

using namespace std::chrono_literals;

TEST(PeriodicLoop, RunsUntilStoppedAndCountsCycles) {
  core::LatencyHistogram histogram;
  PeriodicLoop loop(500us, &histogram);
  std::atomic<bool> stop{false};
  int steps = 0;
  loop.run(stop, [&](core::MonoTime) {
    if (++steps == 10) stop.store(true);
  });
  EXPECT_EQ(steps, 10);
  EXPECT_EQ(loop.counters().cycles.load(), 10u);
  EXPECT_EQ(histogram.summary().count, 10u);
  EXPECT_GE(loop.counters().max_latency_ns.load(), 0);
}

TEST(PeriodicLoop, NeverWakesBeforeItsAbsoluteDeadline) {
  PeriodicLoop loop(2ms);
  std::atomic<bool> stop{false};
  std::vector<core::MonoTime> woke;
  woke.reserve(6);
  const core::MonoTime t0 = mono_now();  // the loop's first deadline is at least t0 + period
  loop.run(stop, [&](core::MonoTime now) {
    woke.push_back(now);
    if (woke.size() == 6) stop.store(true);
  });
  // Deadline i is start + (i + 1) periods with start >= t0, and clock_nanosleep with
  // TIMER_ABSTIME never returns early. How late a wake-up is, is not asserted.
  for (std::size_t i = 0; i < woke.size(); ++i) {
    EXPECT_GE(woke[i] - t0, static_cast<std::int64_t>(i + 1) * 2ms) << "wake-up " << i;
  }
}

TEST(PeriodicLoop, SlowStepIsCountedAsOverrunAndSkipsMissedDeadlines) {
  PeriodicLoop loop(1ms);
  std::atomic<bool> stop{false};
  int steps = 0;
  loop.run(stop, [&](core::MonoTime) {
    std::this_thread::sleep_for(3500us);  // always longer than the period
    if (++steps == 4) stop.store(true);
  });
  EXPECT_EQ(loop.counters().overruns.load(), 4u);
  // Each 3.5 ms step misses at least three 1 ms deadlines.
  EXPECT_GE(loop.counters().missed.load(), 12u);
  EXPECT_EQ(loop.counters().cycles.load(), 4u);
}

}  // namespace
}  // namespace yawscan::daemon
