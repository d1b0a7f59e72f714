// DeviceClock against a simulated scanDrive with known truth: a 1 kHz frame stream whose
// microsecond counter is offset from CLOCK_MONOTONIC and drifts, received with one-sided
// jitter and rare long delays (fixed seeds); the counter wraps and the drive restarts.
#include "yawscan/core/device_clock.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace yawscan::core {
namespace {

constexpr double kBoundNs = 200'000;  // the bound: 0.2 ms after 10 s
constexpr std::int64_t kWarmupFrames = 10'000;
constexpr double kMinDelayNs = 50'000;  // the link's fixed delay, known to the clock

// The drive: host time of a device time (unwrapped µs) given its offset and rate.
struct Drive {
  double host_at_zero_ns = 1234.5678e9;  // host time when the counter read 0
  double ppm = 0;                        // +: the drive's clock runs fast
  double truth_ns(std::int64_t device_us) const {
    return host_at_zero_ns + static_cast<double>(device_us) * 1000.0 / (1.0 + ppm * 1e-6);
  }
};

enum class Jitter { kUniform, kExponential };

// The reception path: 50 µs + 1 ms of uniform (or 1 ms-mean exponential) jitter, and 1 % of
// frames 5-20 ms late.
class Link {
 public:
  Link(std::uint32_t seed, Jitter jitter) : rng_(seed), jitter_(jitter) {}
  double delay_ns() {
    double d = kMinDelayNs + (jitter_ == Jitter::kUniform ? uniform_(rng_) * 1e6 : exp_(rng_));
    if (uniform_(rng_) < 0.01) d += 5e6 + uniform_(rng_) * 15e6;
    return d;
  }

 private:
  std::mt19937 rng_;
  Jitter jitter_;
  std::uniform_real_distribution<double> uniform_{0, 1};
  std::exponential_distribution<double> exp_{1.0 / 1e6};
};

MonoTime at(double ns) { return MonoTime{Nanos{std::llround(ns)}}; }
std::uint32_t raw(std::int64_t device_us) { return static_cast<std::uint32_t>(device_us); }

struct Errors {
  double max = 0, sum_sq = 0;
  std::int64_t n = 0;
  void add(double e) {
    max = std::max(max, std::abs(e));
    sum_sq += e * e;
    ++n;
  }
  double rms() const { return n > 0 ? std::sqrt(sum_sq / static_cast<double>(n)) : 0; }
};

DeviceClockConfig test_config() {
  DeviceClockConfig c;
  c.min_delay = Nanos{static_cast<std::int64_t>(kMinDelayNs)};
  return c;
}

// Feeds `frames` frames at 1 ms of device time from `first_us`; errors after the warm-up.
Errors run(DeviceClock& clock, const Drive& drive, Link& link, std::int64_t first_us,
           std::int64_t frames, std::int64_t warmup = kWarmupFrames, DeviceTime* last = nullptr) {
  Errors e;
  for (std::int64_t i = 0; i < frames; ++i) {
    const std::int64_t d = first_us + i * 1000;
    const double truth = drive.truth_ns(d);
    const DeviceTime t = clock.update(raw(d), at(truth + link.delay_ns()));
    if (i >= warmup) e.add(static_cast<double>(to_ns(t.time)) - truth);
    if (last) *last = t;
  }
  return e;
}

void print(const char* what, const Errors& e) {
  std::printf("%s: after 10 s, max |error| %.1f us, RMS %.1f us over %lld samples\n", what,
              e.max / 1e3, e.rms() / 1e3, static_cast<long long>(e.n));
}

TEST(DeviceClock, AlignsWithin200usAtPlus100PpmUnderMillisecondJitter) {
  DeviceClock clock(test_config());
  const Drive drive{1234.5678e9, +100};
  Link link(1, Jitter::kUniform);
  DeviceTime last;
  const Errors e = run(clock, drive, link, 0, 60'000, kWarmupFrames, &last);
  print("+100 ppm, uniform 1 ms", e);
  EXPECT_LE(e.max, kBoundNs);
  EXPECT_NEAR(last.drift_ppm, 100, 10);
  EXPECT_TRUE(last.locked);
  // offset = host - device at this sample, the 1234.5678 s less what 100 ppm took off since.
  const double want_offset =
      drive.truth_ns(last.device_us) - 1000.0 * static_cast<double>(last.device_us);
  EXPECT_NEAR(static_cast<double>(last.offset.count()), want_offset, kBoundNs);
  EXPECT_EQ(clock.restarts(), 0u);
}

TEST(DeviceClock, AlignsWithin200usAtMinus100PpmUnderMillisecondJitter) {
  DeviceClock clock(test_config());
  const Drive drive{1234.5678e9, -100};
  Link link(2, Jitter::kUniform);
  DeviceTime last;
  const Errors e = run(clock, drive, link, 0, 60'000, kWarmupFrames, &last);
  print("-100 ppm, uniform 1 ms", e);
  EXPECT_LE(e.max, kBoundNs);
  EXPECT_NEAR(last.drift_ppm, -100, 10);
}

TEST(DeviceClock, AlignsUnderExponentialJitterAtTwoHundredPpmEitherWay) {
  for (const double ppm : {+200.0, -200.0}) {
    DeviceClock clock(test_config());
    Link link(3, Jitter::kExponential);
    DeviceTime last;
    const Errors e = run(clock, Drive{1234.5678e9, ppm}, link, 0, 60'000, kWarmupFrames, &last);
    print(ppm > 0 ? "+200 ppm, exponential 1 ms" : "-200 ppm, exponential 1 ms", e);
    EXPECT_LE(e.max, kBoundNs) << ppm << " ppm";
    EXPECT_NEAR(last.drift_ppm, ppm, 10) << ppm << " ppm";
  }
}

TEST(DeviceClock, ReportedDelayIsTheReceptionDelay) {
  DeviceClock clock(test_config());
  const Drive drive{1234.5678e9, +100};
  Link link(4, Jitter::kUniform);
  run(clock, drive, link, 0, 20'000);
  const std::int64_t d = 20'000 * 1000;
  const double truth = drive.truth_ns(d);
  const DeviceTime t = clock.update(raw(d), at(truth + 7e6));  // 7 ms late
  EXPECT_NEAR(static_cast<double>(t.delay.count()), 7e6, kBoundNs);
  EXPECT_NEAR(static_cast<double>(to_ns(t.time)), truth, kBoundNs);
}

TEST(DeviceClock, CounterWrapInTheMiddleOfARunDoesNotDisturbIt) {
  DeviceClock clock(test_config());
  const Drive drive{1234.5678e9, -100};
  Link link(5, Jitter::kUniform);
  const std::int64_t first = (std::int64_t{1} << 32) - 20'000'000;  // wraps 20 s in
  DeviceTime last;
  const Errors e = run(clock, drive, link, first, 40'000, kWarmupFrames, &last);
  print("wrap at 20 s", e);
  EXPECT_LE(e.max, kBoundNs);
  EXPECT_EQ(last.device_us, first + 39'999 * 1000);  // unwrapped past 2^32
  EXPECT_EQ(clock.restarts(), 0u);
  // Other device times convert across the wrap too, both ways.
  for (const std::int64_t d : {last.device_us - 25'000'000, last.device_us + 500}) {
    EXPECT_NEAR(static_cast<double>(to_ns(clock.to_host(raw(d)))), drive.truth_ns(d), kBoundNs);
  }
}

// The drive restarts after 15 s of running from `old_first_us`: no frames for `gap_ns`, then
// its counter begins again at 20 ms. Returns the frame index (after the restart) at which the
// restart was reported, or -1; checks it is reported once and relocks within the bound.
std::int64_t restart_run(std::int64_t old_first_us, double gap_ns, std::uint32_t seed) {
  DeviceClock clock(test_config());
  const Drive before{1234.5678e9, +100};
  Link link(seed, Jitter::kUniform);
  run(clock, before, link, old_first_us, 15'000);
  const std::int64_t old_last_us = old_first_us + 14'999 * 1000;
  Drive after = before;
  const std::int64_t new_first_us = 20'000;
  after.host_at_zero_ns = before.truth_ns(old_last_us) + gap_ns - 20e6;
  std::int64_t reported_at = -1;
  int reports = 0;
  std::int64_t pending = 0;
  Errors e;
  for (std::int64_t i = 0; i < 25'000; ++i) {
    const std::int64_t d = new_first_us + i * 1000;
    const double truth = after.truth_ns(d);
    const DeviceTime t = clock.update(raw(d), at(truth + link.delay_ns()));
    if (t.jump_pending) ++pending;
    if (t.restarted) {
      ++reports;
      reported_at = i;
    }
    if (i < 999) {
      EXPECT_FALSE(t.locked) << "frame " << i << " after the restart";
    }
    if (i >= kWarmupFrames) {
      EXPECT_TRUE(t.locked) << "frame " << i << " after the restart";
      e.add(static_cast<double>(to_ns(t.time)) - truth);
    }
  }
  print("after a restart", e);
  EXPECT_EQ(reports, 1);
  EXPECT_EQ(clock.restarts(), 1u);
  EXPECT_EQ(pending, std::max<std::int64_t>(reported_at, 0));  // every frame before the report
  EXPECT_LE(e.max, kBoundNs);
  return reported_at;
}

TEST(DeviceClock, RestartWithTheCounterGoingBackIsReportedOnceAtOnceAndRelocks) {
  EXPECT_EQ(restart_run(5'000'000, 300e6, 6), 0);
}

TEST(DeviceClock, RestartAfterALongUptimeIsReportedAtOnceThoughTheCounterReadsAsForward) {
  // 50 minutes of uptime: the new counter is more than half the range back, so unwrapping
  // reads it as 21 minutes forward - ahead of the host, which no delay can explain.
  EXPECT_EQ(restart_run(3'000'000'000, 300e6, 7), 0);
}

TEST(DeviceClock, RestartThatReadsAsASmallStepForwardIsConfirmedByARunOfLateFrames) {
  // The counter was 85 ms short of the wrap and the drive took 3 s to come back: the new counter
  // reads as 105 ms forward while the host moved 3 s, which a long delay would look like too.
  const std::int64_t old_first = (std::int64_t{1} << 32) - 85'000 - 14'999 * 1000;
  EXPECT_EQ(restart_run(old_first, 3e9, 8),
            static_cast<std::int64_t>(DeviceClockConfig{}.restart_confirm) - 1);
}

TEST(DeviceClock, AStallThatDeliversQueuedFramesInABurstIsNotARestart) {
  // Host stamps taken after a 140 ms scheduling stall: 140 frames arrive at once.
  DeviceClock clock(test_config());
  const Drive drive{1234.5678e9, -100};
  Link link(9, Jitter::kUniform);
  run(clock, drive, link, 0, 12'000);
  const double burst_at = drive.truth_ns(12'140 * 1000) + 100e3;
  Errors e;
  int unlocked = 0;
  for (std::int64_t i = 12'000; i < 30'000; ++i) {
    const std::int64_t d = i * 1000;
    const double truth = drive.truth_ns(d);
    const double received = i < 12'140 ? burst_at : truth + link.delay_ns();
    const DeviceTime t = clock.update(raw(d), at(received));
    EXPECT_FALSE(t.restarted) << "frame " << i;
    if (!t.locked) ++unlocked;
    EXPECT_EQ(t.jump_pending, !t.locked) << "frame " << i;
    e.add(static_cast<double>(to_ns(t.time)) - truth);
  }
  print("through a 140 ms stall", e);
  EXPECT_LE(e.max, kBoundNs);
  EXPECT_EQ(clock.restarts(), 0u);
  // Frames 12000..12040 were more than reset_jump (100 ms) late: flagged, never restarted.
  EXPECT_EQ(unlocked, 41);
}

TEST(DeviceClock, ToHostConvertsOtherDeviceTimes) {
  DeviceClock clock(test_config());
  EXPECT_EQ(clock.to_host(123), MonoTime{});  // nothing learnt yet
  const Drive drive{1234.5678e9, +100};
  Link link(10, Jitter::kUniform);
  run(clock, drive, link, 0, 15'000);
  for (const std::int64_t d : {14'999'500LL, 14'500'000LL, 15'000'250LL}) {
    EXPECT_NEAR(static_cast<double>(to_ns(clock.to_host(raw(d)))), drive.truth_ns(d), kBoundNs);
  }
}

TEST(DeviceClock, ResetForgetsAndTheNextSampleIsNotARestart) {
  DeviceClock clock(test_config());
  const Drive drive{1234.5678e9, +100};
  Link link(11, Jitter::kUniform);
  run(clock, drive, link, 0, 5'000);
  clock.reset();
  const DeviceTime t = clock.update(raw(1'000), at(5e9));
  EXPECT_FALSE(t.restarted);
  EXPECT_FALSE(t.locked);
  EXPECT_EQ(t.device_us, 1'000);
  EXPECT_EQ(to_ns(t.time), static_cast<std::int64_t>(5e9 - kMinDelayNs));
  EXPECT_EQ(clock.restarts(), 0u);
}

// The bound is not loose: a clock that learns no drift (its fit never spans enough) misses it
// at -200 ppm, and so does one that takes no account of a 0.3 ms fixed link delay.
TEST(DeviceClock, TheBoundCatchesAModelWithoutDriftOrWithTheWrongFixedDelay) {
  DeviceClockConfig no_drift = test_config();
  no_drift.min_fit_span = Nanos{3'600'000'000'000};
  DeviceClock a(no_drift);
  Link link_a(12, Jitter::kUniform);
  const Errors ea = run(a, Drive{1234.5678e9, -200}, link_a, 0, 30'000);
  print("no drift model, -200 ppm", ea);
  EXPECT_GT(ea.max, kBoundNs);

  DeviceClockConfig wrong_delay = test_config();
  wrong_delay.min_delay = Nanos{static_cast<std::int64_t>(kMinDelayNs + 300'000)};
  DeviceClock b(wrong_delay);
  Link link_b(12, Jitter::kUniform);
  const Errors eb = run(b, Drive{1234.5678e9, -200}, link_b, 0, 30'000);
  print("fixed delay wrong by 0.3 ms", eb);
  EXPECT_GT(eb.max, kBoundNs);
}

}  // namespace
}  // namespace yawscan::core
