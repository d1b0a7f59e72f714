#include "yawscan/core/latency_histogram.hpp"

#include <gtest/gtest.h>

namespace yawscan::core {
namespace {

using std::chrono::microseconds;

TEST(LatencyHistogram, EmptySummaryIsZero) {
  LatencyHistogram h;
  const auto s = h.summary();
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.max, Nanos{0});
}

TEST(LatencyHistogram, ExactExtremesAndMean) {
  LatencyHistogram h(Nanos{1000}, 100);
  for (int us : {10, 20, 30, 40}) h.record(microseconds(us));
  const auto s = h.summary();
  EXPECT_EQ(s.count, 4u);
  EXPECT_EQ(s.min, microseconds(10));
  EXPECT_EQ(s.max, microseconds(40));
  EXPECT_EQ(s.avg, microseconds(25));
}

TEST(LatencyHistogram, PercentilesHaveBinResolution) {
  LatencyHistogram h(Nanos{1000}, 1000);
  for (int i = 1; i <= 1000; ++i) h.record(microseconds(i % 100 == 0 ? 500 : 5));
  const auto s = h.summary();
  // 99 % of samples are 5 µs; the 1 % tail is 500 µs.
  EXPECT_EQ(s.p50, microseconds(6));
  EXPECT_EQ(s.p99, microseconds(6));
  EXPECT_EQ(s.p999, microseconds(500));
}

TEST(LatencyHistogram, OverflowStillCountsInMax) {
  LatencyHistogram h(Nanos{1000}, 10);  // bins cover 0..10 µs
  h.record(microseconds(2));
  h.record(microseconds(50));
  const auto s = h.summary();
  EXPECT_EQ(s.overflow, 1u);
  EXPECT_EQ(s.max, microseconds(50));
  EXPECT_EQ(s.p999, microseconds(50));
}

TEST(LatencyHistogram, NegativeLatencyCountsAsZero) {
  LatencyHistogram h;
  h.record(Nanos{-5});
  EXPECT_EQ(h.summary().min, Nanos{0});
}

TEST(LatencyHistogram, ResetForgetsEverything) {
  LatencyHistogram h;
  h.record(microseconds(7));
  h.reset();
  EXPECT_EQ(h.summary().count, 0u);
}

}  // namespace
}  // namespace yawscan::core
