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

TEST(PeriodicLoop, WakesOnAbsoluteDeadlines) {
  PeriodicLoop loop(2ms);
  std::atomic<bool> stop{false};
  core::MonoTime first{}, last{};
  int steps = 0;
  loop.run(stop, [&](core::MonoTime now) {
    if (steps == 0) first = now;
    last = now;
    if (++steps == 6) stop.store(true);
  });
  // Five periods between the first and the sixth wake-up, never fewer (absolute deadlines
  // cannot come early; lateness is not asserted).
  EXPECT_GE(last - first, 5 * 2ms - 1ms);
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
