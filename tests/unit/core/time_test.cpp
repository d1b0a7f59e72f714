#include "yawscan/core/time.hpp"

#include <gtest/gtest.h>

namespace yawscan::core {
namespace {

TEST(MonoTime, RoundTripsNanoseconds) {
  const MonoTime t = mono_from_ns(1'234'567'890);
  EXPECT_EQ(to_ns(t), 1'234'567'890);
  EXPECT_EQ(to_ns(t + std::chrono::microseconds(5)), 1'234'572'890);
}

TEST(MonoTime, DifferenceIsADurationInSeconds) {
  const MonoTime a = mono_from_ns(1'000'000'000);
  const MonoTime b = mono_from_ns(3'500'000'000);
  EXPECT_DOUBLE_EQ(to_seconds(b - a), 2.5);
}

}  // namespace
}  // namespace yawscan::core
