// The shadow (mixed-pixel) filter: points floating between an edge's surfaces are dropped, a
// surface seen head-on is kept whole.
#include "yawscan/core/shadow_filter.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

namespace yawscan::core {
namespace {

constexpr double kStep = std::numbers::pi / 180.0;  // 1 deg
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::size_t run(std::vector<float>& r, double min_deg, int window = 1) {
  std::unique_ptr<bool[]> scratch(new bool[r.size()]);
  return filter_shadows(r, kStep, {min_deg * std::numbers::pi / 180.0, window},
                        {scratch.get(), r.size()});
}

TEST(ShadowFilter, APlaneSeenHeadOnLosesNothing) {
  // A wall 3 m ahead, perpendicular to the fan's middle beam.
  std::vector<float> r;
  for (int i = -40; i <= 40; ++i) r.push_back(static_cast<float>(3.0 / std::cos(i * kStep)));
  const auto before = r;
  EXPECT_EQ(run(r, 10.0), 0u);
  EXPECT_EQ(r, before);
}

TEST(ShadowFilter, AMixedPixelBetweenTwoSurfacesIsDropped) {
  std::vector<float> r(21, 2.0f);
  for (std::size_t i = 11; i < r.size(); ++i) r[i] = 6.0f;  // an edge: 2 m in front of 6 m
  r[10] = 4.1f;                                             // the footprint straddles it
  EXPECT_GE(run(r, 10.0), 1u);
  EXPECT_TRUE(std::isnan(r[10]));
  // Far from the edge the surfaces are whole.
  EXPECT_FLOAT_EQ(r[5], 2.0f);
  EXPECT_FLOAT_EQ(r[15], 6.0f);
}

TEST(ShadowFilter, OffWhenTheAngleIsZeroAndNoReturnsAreNoNeighbours) {
  std::vector<float> r{2.0f, 4.0f, 6.0f};
  EXPECT_EQ(run(r, 0.0), 0u);
  std::vector<float> lonely{kNaN, 4.0f, kNaN};
  EXPECT_EQ(run(lonely, 10.0), 0u);
  EXPECT_FLOAT_EQ(lonely[1], 4.0f);
}

TEST(ShadowFilter, AGrazingSurfaceBelowTheAngleIsDroppedAboveItKept) {
  // A wall met at incidence `a` from its plane: consecutive points step along it.
  for (const double incidence_deg : {5.0, 20.0}) {
    std::vector<float> r;
    const double a = incidence_deg * std::numbers::pi / 180.0;
    // Ranges to a line at distance d from the sensor whose direction makes angle a with beam 0.
    const double d = 1.0;
    for (int i = 0; i < 5; ++i) {
      const double beam = i * kStep;
      r.push_back(static_cast<float>(d / std::sin(a + beam)));
    }
    const std::size_t dropped = run(r, 10.0);
    if (incidence_deg < 10.0) {
      EXPECT_EQ(dropped, r.size()) << incidence_deg;
    } else {
      EXPECT_EQ(dropped, 0u) << incidence_deg;
    }
  }
}

}  // namespace
}  // namespace yawscan::core
