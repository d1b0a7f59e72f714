// AngleHistory: the drive's unwrapped angle at any time between its samples, nothing outside them,
// the newest `capacity` samples kept.
#include "yawscan/core/angle_history.hpp"

#include <gtest/gtest.h>

namespace yawscan::core {
namespace {

MonoTime us(std::int64_t v) { return mono_from_ns(v * 1000); }

TEST(AngleHistory, InterpolatesLinearlyBetweenSamples) {
  AngleHistory h;
  ASSERT_TRUE(h.add(us(1000), 0.5));
  ASSERT_TRUE(h.add(us(2000), 0.7));
  ASSERT_TRUE(h.add(us(3000), 0.6));  // the drive may turn back
  EXPECT_NEAR(*h.angle_at(us(1250)), 0.55, 1e-15);
  EXPECT_NEAR(*h.angle_at(us(1999)), 0.5 + 0.999 * 0.2, 1e-15);
  EXPECT_NEAR(*h.angle_at(us(2500)), 0.65, 1e-15);
  EXPECT_NEAR(*h.angle_at(mono_from_ns(2'000'001)), 0.7 - 1e-7, 1e-15);
}

TEST(AngleHistory, ExactOnEverySampleIncludingOldestAndNewest) {
  AngleHistory h;
  for (int i = 0; i < 5; ++i) h.add(us(1000 * i), 0.1 * i * i);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(*h.angle_at(us(1000 * i)), 0.1 * i * i) << i;
}

TEST(AngleHistory, NoAngleOutsideTheSamplesOrWhenEmpty) {
  AngleHistory h;
  EXPECT_TRUE(h.empty());
  EXPECT_FALSE(h.angle_at(us(0)).has_value());
  h.add(us(1000), 1.0);
  EXPECT_FALSE(h.angle_at(us(999)).has_value());
  EXPECT_EQ(*h.angle_at(us(1000)), 1.0);  // one sample answers for its own time only
  EXPECT_FALSE(h.angle_at(us(1001)).has_value());
  h.add(us(2000), 2.0);
  EXPECT_FALSE(h.angle_at(us(1000) - Nanos{1}).has_value());
  EXPECT_FALSE(h.angle_at(us(2000) + Nanos{1}).has_value());
  EXPECT_TRUE(h.angle_at(us(2000)).has_value());
}

TEST(AngleHistory, UnwrappedAnglesInterpolateAcrossTurnsWithoutWrapping) {
  AngleHistory h;
  h.add(us(0), 6.2);
  h.add(us(1000), 6.4);  // past 2 pi
  h.add(us(2000), 25.0);
  EXPECT_NEAR(*h.angle_at(us(500)), 6.3, 1e-15);
  EXPECT_NEAR(*h.angle_at(us(1500)), 15.7, 1e-13);
}

TEST(AngleHistory, RefusesSamplesNotNewerThanTheNewest) {
  AngleHistory h;
  EXPECT_TRUE(h.add(us(10), 1.0));
  EXPECT_FALSE(h.add(us(10), 5.0));
  EXPECT_FALSE(h.add(us(5), 5.0));
  EXPECT_EQ(h.size(), 1u);
  EXPECT_EQ(h.newest().angle_rad, 1.0);
}

TEST(AngleHistory, RingWrapKeepsTheNewestCapacitySamples) {
  AngleHistory h(4);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(h.add(us(1000 * i), 0.25 * i));
  EXPECT_EQ(h.size(), 4u);
  EXPECT_EQ(h.oldest().time, us(6000));
  EXPECT_EQ(h.newest().time, us(9000));
  EXPECT_EQ(h.get(1).angle_rad, 1.75);
  EXPECT_FALSE(h.angle_at(us(5999)).has_value());
  for (const std::int64_t t : {6000, 6500, 7250, 8999, 9000}) {
    EXPECT_NEAR(*h.angle_at(us(t)), 0.25 * static_cast<double>(t) / 1000.0, 1e-15) << t;
  }
  h.clear();
  EXPECT_TRUE(h.empty());
  EXPECT_FALSE(h.angle_at(us(7000)).has_value());
}

}  // namespace
}  // namespace yawscan::core
