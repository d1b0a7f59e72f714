// Scanner geometry: the two patterns' beam directions, the drive's turn, and the mount.
#include "yawscan/core/scanner_geometry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <vector>

namespace yawscan::core {
namespace {

constexpr double kPi = std::numbers::pi;

void expect_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  EXPECT_NEAR((a - b).norm(), 0.0, 1e-12) << a.transpose() << " vs " << b.transpose();
}

TEST(ScannerGeometry, YawingFanRunsFromStraightDownOverTheHorizonToStraightUp) {
  expect_near(beam_direction(ScanPattern::kYawing, 0.0), {0, 0, -1});
  expect_near(beam_direction(ScanPattern::kYawing, kPi / 2), {1, 0, 0});
  expect_near(beam_direction(ScanPattern::kYawing, kPi), {0, 0, 1});
}

TEST(ScannerGeometry, YawingTopFanFacesUp) {
  expect_near(beam_direction(ScanPattern::kYawingTop, 0.0), {1, 0, 0});
  expect_near(beam_direction(ScanPattern::kYawingTop, kPi / 2), {0, 0, 1});
  expect_near(beam_direction(ScanPattern::kYawingTop, kPi), {-1, 0, 0});
  EXPECT_DOUBLE_EQ(turn_per_scan_rad(ScanPattern::kYawingTop), kPi);
  EXPECT_DOUBLE_EQ(turn_per_scan_rad(ScanPattern::kYawing), 2 * kPi);
}

TEST(ScannerGeometry, TheDriveTurnsTheFanAndItsOffsetAboutTheUprightAxis) {
  ScannerMount m;
  m.drive_in_base.translation() = Eigen::Vector3d(0.2, 0.0, 0.5);
  m.lms_in_drive = Eigen::Vector3d(0.05, 0.0, 0.1);
  const BeamRay r = beam_in_base(m, kPi / 2, kPi / 2);  // drive at 90 deg: the fan looks left
  expect_near(r.direction, {0, 1, 0});
  expect_near(r.origin, {0.2, 0.05, 0.6});
  EXPECT_NEAR(r.direction.norm(), 1.0, 1e-12);
}

TEST(ScannerGeometry, AFullYawingTurnCoversEveryDirection) {
  // Every direction on a coarse sphere grid lies within 1 deg of some beam of a 1 x 1 deg scan.
  ScannerMount m;
  std::vector<Eigen::Vector3d> beams;  // the turn's 360 x 181 beams, computed once
  beams.reserve(360 * 181);
  for (int d = 0; d < 360; ++d) {
    for (int b = 0; b <= 180; ++b)
      beams.push_back(beam_in_base(m, d * kPi / 180, b * kPi / 180).direction);
  }
  for (int el = -85; el <= 85; el += 17) {
    for (int az = 0; az < 360; az += 23) {
      const double e = el * kPi / 180, a = az * kPi / 180;
      const Eigen::Vector3d want(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
      double closest = -1.0;  // the largest cosine: the smallest angle
      for (const Eigen::Vector3d& r : beams) closest = std::max(closest, r.dot(want));
      EXPECT_LT(std::acos(std::min(1.0, closest)), kPi / 180) << el << " " << az;
    }
  }
}

}  // namespace
}  // namespace yawscan::core
