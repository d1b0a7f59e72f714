// LMS scan times from reception times: line time, internal delay, per-beam offsets.
#include "yawscan/drivers/lms/lms_timestamps.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace yawscan::drivers::lms {
namespace {

constexpr double kPeriod = 1e9 / 75.0;

TEST(LmsTimestamps, LineTimeIsTenBitsPerByte) {
  EXPECT_EQ(LmsTimestamper::line_time(372, 38400).count(), 96'875'000);  // 96.9 ms
  EXPECT_EQ(LmsTimestamper::line_time(732, 500000).count(), 14'640'000);
}

TEST(LmsTimestamps, BeamTimesFromJitteryReceptionMatchTheTruth) {
  // A 500 kbaud stream of 180 x 1 deg scans; truth: sweep k ends at t0 + k T.
  LmsTimestamper stamper;
  std::mt19937 rng(7);
  std::exponential_distribution<double> jitter(1.0 / 500e3);  // 0.5 ms mean reception delay
  const Variant v{180, 100};
  const CountWord count{181, false, 0, Units::kMm};
  const std::size_t bytes = 10 + 2 * 181;
  double worst = 0;
  for (int k = 0; k < 1500; ++k) {
    const double sweep_end = 2e9 + k * kPeriod;
    const double rx_end = sweep_end + 6'666'667 +
                          static_cast<double>(LmsTimestamper::line_time(bytes, 500000).count()) +
                          std::min(jitter(rng), 5e6);
    const ScanTiming t = stamper.stamp(
        core::MonoTime{core::Nanos{static_cast<std::int64_t>(rx_end)}}, bytes, 500000, count, v);
    if (k < 600) continue;
    for (std::size_t i : {std::size_t{0}, std::size_t{90}, std::size_t{180}}) {
      const double truth = sweep_end - (180.0 - static_cast<double>(i)) / 360.0 * kPeriod;
      worst = std::max(worst, std::abs(static_cast<double>(core::to_ns(t.beam_time(i))) - truth));
    }
  }
  std::printf("beam times within %.1f us of the truth\n", worst / 1e3);
  EXPECT_LT(worst, 100e3);
}

TEST(LmsTimestamps, InterlacedHalvesGetTheirOwnRevolution) {
  LmsTimestamper stamper;
  const Variant v{180, 50};
  const ScanTiming t = stamper.stamp(core::MonoTime{core::Nanos{1'000'000'000}}, 732, 500000,
                                     CountWord{361, false, 0, Units::kCm}, v);
  EXPECT_EQ(t.revolutions, 2);
  // Value 1 (0.5 deg) was measured one revolution after value 0 (0 deg), plus 0.5 deg of sweep.
  const double d = static_cast<double>((t.beam_time(1) - t.beam_time(0)).count());
  EXPECT_NEAR(d, kPeriod + 0.5 / 360.0 * kPeriod, 2.0);
  EXPECT_EQ(t.beam_time(360),
            t.sweep_end - core::Nanos{static_cast<std::int64_t>(std::llround(kPeriod))});
  EXPECT_EQ(
      t.beam_time(359),
      t.sweep_end - core::Nanos{static_cast<std::int64_t>(std::llround(0.5 / 360.0 * kPeriod))});
}

TEST(LmsTimestamps, PartialScansStartAtTheirOffset) {
  LmsTimestamper stamper;
  const ScanTiming t = stamper.stamp(core::MonoTime{core::Nanos{1'000'000'000}}, 370, 500000,
                                     CountWord{180, true, 2, Units::kCm}, Variant{180, 50});
  EXPECT_EQ(t.revolutions, 1);
  EXPECT_DOUBLE_EQ(t.angle_deg(0), 0.5);
  EXPECT_DOUBLE_EQ(t.angle_deg(179), 179.5);
  const ScanTiming q = stamper.stamp(core::MonoTime{core::Nanos{1'013'333'333}}, 210, 500000,
                                     CountWord{100, true, 3, Units::kCm}, Variant{100, 25});
  EXPECT_DOUBLE_EQ(q.angle_deg(0), 40.75);
}

}  // namespace
}  // namespace yawscan::drivers::lms
