// Point selection by elevation (paper 000 §3.1): on a turning scanner's sphere about 2/pi of the
// points stay for n_sd = 1 and 1/n_sd of that for larger ratios, the kept density is uniform over
// the sphere, the result is deterministic, and range limits and NaN points are honoured.
#include "yawscan/core/registration/point_selection.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "synthetic_room.hpp"

namespace yawscan::core::registration {
namespace {

constexpr double kPi = std::numbers::pi;

// An ideal yawing scan of a sphere of radius 5 m: 0.5 deg lines, 0.5 deg beams.
Cloud sphere_scan() {
  Cloud c;
  for (int l = 0; l < 720; ++l) {
    const double theta = l * kPi / 360.0;
    for (int b = 0; b <= 360; ++b) {
      const Eigen::Vector3d d = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) *
                                beam_direction(ScanPattern::kYawing, b * kPi / 360.0);
      CloudPoint p;
      p.world = (5.0 * d).cast<float>();
      p.line = std::uint32_t(l);
      p.beam = std::uint16_t(b);
      c.push(p);
    }
  }
  return c;
}

TEST(PointSelection, KeepsTwoOverPiOfASphereScanDividedByTheSamplingRatio) {
  const Cloud c = sphere_scan();
  std::vector<std::uint32_t> kept;
  for (double n_sd : {1.0, 2.0, 4.0, 10.0}) {
    PointSelectionConfig config;
    config.sampling_ratio = n_sd;
    const auto stats = select_points(world_points(c), Eigen::Vector3f::Zero(),
                                     Eigen::Vector3f::UnitZ(), config, kept);
    EXPECT_EQ(stats.total, c.size());
    EXPECT_EQ(stats.kept, kept.size());
    EXPECT_NEAR(stats.kept_fraction(), 2.0 / kPi / n_sd, 0.01 / n_sd) << "n_sd " << n_sd;
  }
}

TEST(PointSelection, MakesTheDensityUniformOverTheSphere) {
  const Cloud c = sphere_scan();
  std::vector<std::uint32_t> kept;
  PointSelectionConfig config;
  config.sampling_ratio = 2.0;
  select_points(world_points(c), Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitZ(), config, kept);
  // Points per steradian in 9 elevation bands of 20 deg: before, the band at the pole is ~10x
  // denser than at the horizon; after, all bands are within 5 % of the mean.
  constexpr int kBands = 9;
  std::array<double, kBands> before{}, after{};
  auto band = [&](std::size_t i) {
    const double elev = std::asin(std::clamp(double(c.z[i]) / 5.0, -1.0, 1.0));
    return std::min(kBands - 1, int((elev + kPi / 2) / (kPi / kBands)));
  };
  for (std::size_t i = 0; i < c.size(); ++i) before[std::size_t(band(i))] += 1.0;
  for (auto i : kept) after[std::size_t(band(i))] += 1.0;
  double mean = 0.0;
  for (int k = 0; k < kBands; ++k) {
    const double lo = -kPi / 2 + k * kPi / kBands, hi = lo + kPi / kBands;
    const double solid = 2.0 * kPi * (std::sin(hi) - std::sin(lo));
    before[std::size_t(k)] /= solid;
    after[std::size_t(k)] /= solid;
    mean += after[std::size_t(k)] / kBands;
  }
  EXPECT_GT(before[0] / before[4], 5.0);
  for (int k = 0; k < kBands; ++k) EXPECT_NEAR(after[std::size_t(k)] / mean, 1.0, 0.05) << k;
}

TEST(PointSelection, IsDeterministicAndHonoursRangeLimitsAndNaN) {
  Cloud c = test::scan_room(ScanPattern::kYawing, 3.0, 4.0, 0.3);
  c.x[5] = std::numeric_limits<float>::quiet_NaN();
  PointSelectionConfig config;
  config.min_range_m = 1.0;
  config.max_range_m = 4.0;
  const Eigen::Vector3f origin(3.0f, 4.0f, 0.8f);
  std::vector<std::uint32_t> a, b;
  select_points(world_points(c), origin, Eigen::Vector3f::UnitZ(), config, a);
  select_points(world_points(c), origin, Eigen::Vector3f::UnitZ(), config, b);
  EXPECT_EQ(a, b);
  ASSERT_FALSE(a.empty());
  for (auto i : a) {
    const float r = (world_points(c).at(i) - origin).norm();
    EXPECT_GE(r, 1.0f);
    EXPECT_LE(r, 4.0f);
    EXPECT_NE(i, 5u);
  }
}

TEST(PointSelection, FollowsTheTurningAxisOfANoddingScanner) {
  // The same sphere turned so that the turning axis is y (a nodding scanner): with the axis
  // given as y the kept fraction is again 2/pi; with the wrong axis it is not.
  Cloud c = sphere_scan();
  for (std::size_t i = 0; i < c.size(); ++i) std::swap(c.y[i], c.z[i]);
  std::vector<std::uint32_t> kept;
  const auto right =
      select_points(world_points(c), Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitY(), {}, kept);
  const auto wrong =
      select_points(world_points(c), Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitZ(), {}, kept);
  EXPECT_NEAR(right.kept_fraction(), 2.0 / kPi, 0.01);
  EXPECT_GT(std::abs(wrong.kept_fraction() - 2.0 / kPi), 0.05);
}

}  // namespace
}  // namespace yawscan::core::registration
