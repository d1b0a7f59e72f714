// ScanClock against a simulated line with known truth: sweeps on a 75 Hz grid whose true
// period is off the nominal, reception delayed by positive jitter with rare long stalls.
#include "yawscan/core/scan_clock.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace yawscan::core {
namespace {

constexpr std::int64_t kNominal = 13'333'333;

struct Line {
  double ppm = 0;
  double jitter_mean_ns = 1'000'000;  // 1 ms exponential
  double stall_probability = 0.01;    // 8 ms stalls
  int revolutions_per_scan = 1;
};

// Returns the worst |smoothed - truth| after warm-up, and the worst raw jitter seen.
std::pair<double, double> run(const Line& line, int scans, std::uint32_t seed, ScanClock& clock,
                              int warmup = 300) {
  std::mt19937 rng(seed);
  std::exponential_distribution<double> jitter(1.0 / line.jitter_mean_ns);
  std::uniform_real_distribution<double> u(0, 1);
  const double period = kNominal * (1.0 + line.ppm * 1e-6);
  const double t0 = 5e9;
  double worst = 0, worst_raw = 0;
  for (int i = 0; i < scans; ++i) {
    const double truth = t0 + i * line.revolutions_per_scan * period;
    // Delays up to 12 ms (a period minus the clock's 1 ms margin): 1 ms mean, 8 ms stalls.
    double delay = std::min(jitter(rng), 4e6);
    if (u(rng) < line.stall_probability) delay += 8e6;
    worst_raw = std::max(worst_raw, delay);
    const ScanTime st = clock.update(MonoTime{Nanos{static_cast<std::int64_t>(truth + delay)}});
    if (i >= warmup)
      worst = std::max(worst, std::abs(static_cast<double>(to_ns(st.sweep_end)) - truth));
  }
  return {worst, worst_raw};
}

TEST(ScanClock, RemovesReceptionJitter) {
  ScanClock clock;
  const auto [worst, worst_raw] = run(Line{}, 3000, 1, clock);
  std::printf("jitter: raw up to %.2f ms, smoothed within %.1f us\n", worst_raw / 1e6, worst / 1e3);
  EXPECT_GT(worst_raw, 8e6);
  EXPECT_LT(worst, 100e3);  // 100 us: two orders below the raw jitter
}

TEST(ScanClock, LearnsAPeriodOffTheNominal) {
  ScanClock clock;
  Line line;
  line.ppm = 150;  // the sensor's clock runs 150 ppm slow
  const auto [worst, worst_raw] = run(line, 4000, 2, clock);
  std::printf("150 ppm: smoothed within %.1f us\n", worst / 1e3);
  EXPECT_LT(worst, 150e3);
  ScanTime st =
      clock.update(MonoTime{Nanos{static_cast<std::int64_t>(5e9 + 4000 * kNominal * 1.00015)}});
  EXPECT_NEAR(static_cast<double>(st.period.count()), kNominal * 1.00015, 100.0);  // 7.5 ppm
}

TEST(ScanClock, FollowsInterlacedScansEverySecondRevolution) {
  ScanClock clock;
  Line line;
  line.revolutions_per_scan = 2;
  const auto [worst, _] = run(line, 2000, 3, clock);
  EXPECT_LT(worst, 100e3);
}

TEST(ScanClock, DroppedScansKeepTheirRevolutionNumbers) {
  ScanClock clock;
  std::int64_t last = -1;
  for (int i = 0; i < 400; ++i) {
    if (i % 7 == 3) continue;  // the line was busy: no telegram for that revolution
    const ScanTime st =
        clock.update(MonoTime{Nanos{1'000'000'000 + i * kNominal + (i % 5) * 200'000}});
    if (last >= 0 && i > 20) {
      EXPECT_EQ(st.revolution, i);
    }
    last = st.revolution;
  }
}

TEST(ScanClock, RelocksWhenTheSensorRestartsWithANewPhase) {
  ScanClock clock;
  for (int i = 0; i < 300; ++i) clock.update(MonoTime{Nanos{1'000'000'000 + i * kNominal}});
  // Restart: the new sweeps are 5 ms later on the grid than the old phase predicts.
  bool restarted = false;
  ScanTime st;
  for (int i = 0; i < 40; ++i) {
    const std::int64_t truth = 1'000'000'000 + (400 + i) * kNominal + 5'000'000;
    st = clock.update(MonoTime{Nanos{truth}});
    restarted = restarted || st.restarted;
    if (i == 39) {
      EXPECT_NEAR(static_cast<double>(to_ns(st.sweep_end)), static_cast<double>(truth), 1000.0);
    }
  }
  EXPECT_TRUE(restarted);
}

TEST(BeamOffset, SpreadsBeamsOverTheSweepAndRevolutions) {
  const Nanos p{kNominal};
  auto near = [](Nanos got, double want_ns) {
    return std::abs(static_cast<double>(got.count()) - want_ns) <= 1.0;
  };
  EXPECT_TRUE(near(beam_offset(180.0, 0, 1, p), 0));  // the last beam ends the sweep
  EXPECT_TRUE(
      near(beam_offset(0.0, 0, 1, p), -kNominal / 2.0));  // the first: half a period earlier
  EXPECT_TRUE(near(beam_offset(90.0, 0, 1, p), -kNominal / 4.0));
  EXPECT_TRUE(near(beam_offset(180.0, 0, 2, p),
                   -static_cast<double>(kNominal)));  // first of two revolutions
  EXPECT_TRUE(near(beam_offset(180.0, 1, 2, p), 0));
}

}  // namespace
}  // namespace yawscan::core
