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

// A long period: without the doorbell the loop would sleep a whole second; each ring steps it at
// once (on this machine within milliseconds; the test allows far more) and the deadline stays.
TEST(PeriodicLoop, ADoorbellStepsTheLoopAtOnceBetweenDeadlines) {
  Doorbell bell;
  PeriodicLoop loop(std::chrono::seconds(5), nullptr, &bell);
  std::atomic<bool> stop{false};
  std::atomic<int> steps{0};
  std::thread t([&] { loop.run(stop, [&](core::MonoTime) { steps.fetch_add(1); }); });
  const core::MonoTime t0 = mono_now();
  for (int i = 1; i <= 3; ++i) {
    bell.ring();
    for (int k = 0; k < 20000 && steps.load() < i; ++k) std::this_thread::sleep_for(100us);
    EXPECT_EQ(steps.load(), i);
  }
  EXPECT_LT(mono_now() - t0, std::chrono::seconds(4));  // none waited for the 5 s deadline
  EXPECT_EQ(loop.counters().rung.load(), 3u);
  EXPECT_EQ(loop.counters().cycles.load(), 0u);  // no deadline came
  stop.store(true);
  bell.ring();  // wakes it to see the stop
  t.join();
}

TEST(Doorbell, ARingBeforeTheWaitIsNotLostAndNoRingWaitsForTheDeadline) {
  Doorbell bell;
  bell.ring();
  EXPECT_TRUE(bell.wait_until(mono_now() + std::chrono::seconds(10)));  // returns at once
  const core::MonoTime deadline = mono_now() + 20ms;
  EXPECT_FALSE(bell.wait_until(deadline));
  EXPECT_GE(mono_now(), deadline);
  EXPECT_EQ(bell.rings(), 1u);
}

}  // namespace
}  // namespace yawscan::daemon
