// Virtual 2D scans from a synthetic 3D scan of a room with a table-high box in it.
#include "yawscan/core/map2d/virtual_scan.hpp"

#include "synthetic_room.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace yawscan::core::map2d {
namespace {

using test::on_table;
using test::scan_room;
using test::wall_distance;

TEST(VirtualScan, FarthestPointPerLineSeesTheWallsBehindTheTable) {
  const Cloud c = scan_room(ScanPattern::kYawing, 3.0, 3.5, 0.4);
  Scan2 s;
  make_virtual_scan(c, VirtualScanConfig{}, s);
  EXPECT_EQ(s.index, 7u);
  EXPECT_NEAR(s.odometry.x, 3.0, 1e-12);
  EXPECT_NEAR(s.odometry.yaw, 0.4, 1e-12);
  EXPECT_EQ(s.points.size(), 360u);  // one per vertical line
  for (const ScanPoint2& p : s.points) {
    const Eigen::Vector2d w = s.odometry.apply(p.p);
    EXPECT_LT(wall_distance(w), 1e-4) << w.transpose();
  }
  for (std::size_t i = 1; i < s.points.size(); ++i) {
    EXPECT_LE(s.points[i - 1].bearing, s.points[i].bearing);
  }
}

TEST(VirtualScan, YawingTopKeepsTwoPointsPerLineOneEachSide) {
  const Cloud c = scan_room(ScanPattern::kYawingTop, 3.0, 3.5, -1.0);
  Scan2 s;
  make_virtual_scan(c, VirtualScanConfig{}, s);
  EXPECT_EQ(s.points.size(), 360u);  // 180 lines, two sides
  int table = 0;
  for (const ScanPoint2& p : s.points) {
    const Eigen::Vector2d w = s.odometry.apply(p.p);
    EXPECT_LT(wall_distance(w), 1e-4) << w.transpose();
    table += on_table(w) ? 1 : 0;
  }
  EXPECT_EQ(table, 0);
}

TEST(VirtualScan, TheFarthestBandsMeanSitsOnTheWallWhereTheFarthestPointLiesBehindIt) {
  // With 1.5 cm range noise the farthest of the ~30 wall points a vertical line has in the height
  // band lies ~1.5 sigma behind the wall; the mean of the points within 5 sigma of it is on it,
  // within 3 sigma (the default) 0.2-0.3 sigma behind it.
  constexpr double kSigma = 0.015;
  auto mean_outside = [](const Scan2& s) {
    double sum = 0.0;
    for (const ScanPoint2& p : s.points) {
      const Eigen::Vector2d w = s.odometry.apply(p.p);
      sum += std::max({-w.x(), w.x() - 10.0, -w.y(), w.y() - 8.0});  // > 0: behind the wall
    }
    return sum / static_cast<double>(s.points.size());
  };
  VirtualScanConfig farthest_alone;
  farthest_alone.farthest_band_sigmas = 0.0;
  farthest_alone.sigma_range_m = kSigma;
  VirtualScanConfig band = farthest_alone;
  band.farthest_band_sigmas = 5.0;
  VirtualScanConfig narrow = farthest_alone;  // the default: less clutter in front of walls
  narrow.farthest_band_sigmas = 3.0;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const Cloud c = scan_room(ScanPattern::kYawing, 3.0, 3.5, 0.4, 7, 1'000'000'000, kSigma, seed);
    Scan2 alone, mean, narrow_mean;
    make_virtual_scan(c, farthest_alone, alone);
    make_virtual_scan(c, band, mean);
    make_virtual_scan(c, narrow, narrow_mean);
    ASSERT_EQ(alone.points.size(), 360u);
    ASSERT_EQ(mean.points.size(), 360u);
    ASSERT_EQ(narrow_mean.points.size(), 360u);
    EXPECT_GT(mean_outside(alone), 1.2 * kSigma) << seed;
    EXPECT_LT(std::abs(mean_outside(mean)), 0.2 * kSigma) << seed;
    EXPECT_GT(mean_outside(narrow_mean), 0.05 * kSigma) << seed;  // a little behind: the band
    EXPECT_LT(mean_outside(narrow_mean), 0.4 * kSigma) << seed;   // cuts the near side's tail
  }
}

TEST(VirtualScan, AFreeStandingMachineIsMarkedAnObjectAWallUnderAWindowIsNot) {
  // A 1.6 m machine in front of the east wall hides it in the band: the lines over it see the
  // ceiling beyond, so their farthest point in the band is on the machine. The west wall has a
  // window from 1.0 m up: its lines end low too, but nothing is seen beyond them.
  test::Scene scene;
  const test::Box machine{{6.5, 2.0, 0.0}, {7.0, 5.0, 1.6}};
  scene.boxes = {machine};
  scene.window = test::Box{{-0.1, 2.0, 1.0}, {0.1, 5.0, 2.8}};
  const Cloud c = test::scan_scene(scene, ScanPattern::kYawing, 3.0, 3.5, 0.0);
  const auto on_machine = [&](const Eigen::Vector2d& w) {
    return w.x() > 6.49 && w.x() < 7.01 && w.y() > 1.99 && w.y() < 5.01;
  };
  const auto under_window = [](const Eigen::Vector2d& w) {
    return std::abs(w.x()) < 1e-3 && w.y() > 2.0 && w.y() < 5.0;
  };
  VirtualScanConfig config;
  config.farthest_min_top_m = 2.0;
  Scan2 s;
  make_virtual_scan(c, config, s);
  int machine_points = 0, window_points = 0, objects = 0;
  for (const ScanPoint2& p : s.points) {
    const Eigen::Vector2d w = s.odometry.apply(p.p);
    objects += p.object ? 1 : 0;
    if (on_machine(w)) {
      ++machine_points;
      EXPECT_TRUE(p.object) << w.transpose();
    } else {
      EXPECT_FALSE(p.object) << w.transpose();  // walls, including the one under the window
      EXPECT_LT(wall_distance(w), 1e-4) << w.transpose();
    }
    window_points += under_window(w) ? 1 : 0;
  }
  // The machine's west face spans 2 atan(1.5 / 3.5) ~ 46 deg, less the lines near its edges that
  // see the wall above it in the band.
  EXPECT_GT(machine_points, 25);
  EXPECT_EQ(objects, machine_points);
  EXPECT_GT(window_points, 40);  // 2 atan(1.5 / 3) ~ 53 deg

  // Without the check (the default, the paper's rule) nothing is marked.
  make_virtual_scan(c, VirtualScanConfig{}, s);
  EXPECT_TRUE(
      std::none_of(s.points.begin(), s.points.end(), [](const ScanPoint2& p) { return p.object; }));
}

TEST(VirtualScan, AnOvenTallerThanTheBandIsAnObjectTheWallsUpToTheCeilingAreNot) {
  // A 2.35 m oven in front of the north wall fills the whole band (up to 2.2 m); the lines over
  // it see the wall behind above it. Its surface's top is measured above the band, so a minimum
  // top above the band (2.5 m) marks it; the room's walls go up to the 2.8 m ceiling and stay
  // walls, and the ceiling passing the oven's range above it does not make the oven taller.
  test::Scene scene;
  const test::Box oven{{2.0, 7.0, 0.0}, {5.0, 8.0, 2.35}};
  scene.boxes = {oven};
  const Cloud c = test::scan_scene(scene, ScanPattern::kYawingTop, 3.5, 3.5, 0.0);
  const auto on_oven = [](const Eigen::Vector2d& w) {
    return std::abs(w.y() - 7.0) < 1e-3 && w.x() > 1.99 && w.x() < 5.01;
  };
  VirtualScanConfig config;
  config.farthest_min_top_m = 2.5;
  Scan2 s;
  make_virtual_scan(c, config, s);
  int oven_points = 0;
  for (const ScanPoint2& p : s.points) {
    const Eigen::Vector2d w = s.odometry.apply(p.p);
    if (on_oven(w)) {
      ++oven_points;
      EXPECT_TRUE(p.object) << w.transpose();
    } else {
      EXPECT_FALSE(p.object) << w.transpose();
      EXPECT_LT(wall_distance(w), 1e-4) << w.transpose();
    }
  }
  EXPECT_GT(oven_points, 30);  // 2 atan(1.5 / 3.5) ~ 46 deg of lines
  // A minimum top within the band cannot see that: the oven is a wall.
  config.farthest_min_top_m = 2.0;
  make_virtual_scan(c, config, s);
  for (const ScanPoint2& p : s.points) EXPECT_FALSE(p.object);
}

TEST(VirtualScan, ASurfaceHangingOverOpenSpaceGivesNoPointWhenAskedWallsStandingOnTheFloorDo) {
  // A lintel-like beam from 1.9 m to the 2.8 m ceiling, 2.5 m east of the robot; under it the
  // beams go on to the east wall 7 m away, beyond the 6 m range window: the beam's face is the
  // farthest in the band (a door's lintel with the next room out of reach, a table's edge).
  test::Scene scene;
  scene.boxes = {test::Box{{5.5, 2.0, 1.9}, {5.6, 5.0, 2.8}}};
  const Cloud c = test::scan_scene(scene, ScanPattern::kYawingTop, 3.0, 3.5, 0.0);
  const auto on_beam = [](const Eigen::Vector2d& w) {
    return w.x() > 5.49 && w.x() < 5.61 && w.y() > 1.99 && w.y() < 5.01;  // its face or edge
  };
  VirtualScanConfig config;
  config.max_range_m = 6.0;
  Scan2 kept, dropped;
  make_virtual_scan(c, config, kept);
  config.farthest_drop_overhangs = true;
  make_virtual_scan(c, config, dropped);
  const auto count = [&](const Scan2& s, bool beam) {
    return std::count_if(s.points.begin(), s.points.end(), [&](const ScanPoint2& p) {
      return on_beam(s.odometry.apply(p.p)) == beam;
    });
  };
  EXPECT_GT(count(kept, true), 40);  // 2 atan(1.5 / 2.5) ~ 62 deg of lines see the beam
  EXPECT_EQ(count(dropped, true), 0);
  // Every other point, each on a wall, stays.
  EXPECT_EQ(count(dropped, false), count(kept, false));
  for (const ScanPoint2& p : dropped.points) {
    EXPECT_LT(wall_distance(dropped.odometry.apply(p.p)), 1e-4);
  }
  // A partition with a hatch from 1.0 to 1.5 m that shows the space behind: its run above the
  // hatch hangs, the one below stands on the floor; the surface stands.
  test::Scene hatch;
  hatch.boxes = {test::Box{{5.5, 2.0, 0.0}, {5.6, 5.0, 1.0}},
                 test::Box{{5.5, 2.0, 1.5}, {5.6, 5.0, 3.0}}};
  Scan2 partition;
  make_virtual_scan(test::scan_scene(hatch, ScanPattern::kYawingTop, 3.0, 3.5, 0.0), config,
                    partition);
  EXPECT_GT(count(partition, true), 40);
  // The walls behind the table (nearer below them) are not overhangs.
  VirtualScanConfig full;
  full.farthest_drop_overhangs = true;
  Scan2 room;
  make_virtual_scan(scan_room(ScanPattern::kYawingTop, 3.0, 3.5, 0.0), full, room);
  EXPECT_EQ(room.points.size(), 360u);
}

TEST(VirtualScan, NearestPerBearingAndTheHorizontalSliceSeeTheTable) {
  const Cloud c = scan_room(ScanPattern::kYawing, 3.0, 3.5, 0.0);
  for (const auto& config : {virtual_scan_preset("nearest").value(), slice_config()}) {
    Scan2 s;
    make_virtual_scan(c, config, s);
    ASSERT_GT(s.points.size(), 250u);  // 1 deg lines in 1 deg bins: a few bins alias empty
    int table = 0;
    for (const ScanPoint2& p : s.points) table += on_table(s.odometry.apply(p.p)) ? 1 : 0;
    // The table's west face spans 2 atan(1.5 / 3) ~ 53 deg seen from (3, 3.5), less aliased bins.
    EXPECT_GT(table, 30);
  }
}

TEST(VirtualScan, HeightBandAndRangeWindowFilter) {
  const Cloud c = scan_room(ScanPattern::kYawing, 3.0, 3.5, 0.0);
  VirtualScanConfig config;
  config.max_range_m = 4.0;  // only the west wall (3 m) and parts of the south/north walls
  Scan2 s;
  make_virtual_scan(c, config, s);
  ASSERT_FALSE(s.points.empty());
  for (const ScanPoint2& p : s.points) EXPECT_LE(p.p.norm(), 4.0 + 1e-9);
  config = VirtualScanConfig{};
  config.min_z_m = 5.0;  // above the ceiling: nothing
  make_virtual_scan(c, config, s);
  EXPECT_TRUE(s.points.empty());
}

TEST(VirtualScan, PointCovarianceIsRangeAlongTheRayAndAngleAcrossIt) {
  VirtualScanConfig config;
  config.sigma_range_m = 0.02;
  config.sigma_bearing_rad = 0.01;
  config.sigma_motion_m = 0.0;
  const Eigen::Matrix2d c = point_covariance({0.0, 5.0}, config);
  EXPECT_NEAR(c(1, 1), 0.02 * 0.02, 1e-12);         // along the ray (y)
  EXPECT_NEAR(c(0, 0), 25.0 * 0.01 * 0.01, 1e-12);  // across it
  EXPECT_NEAR(c(0, 1), 0.0, 1e-12);
  const Eigen::Matrix2d origin = point_covariance({0.0, 0.0}, config);
  EXPECT_TRUE(origin.allFinite());
}

TEST(VirtualScan, PresetNamesAndAnUnknownOne) {
  EXPECT_EQ(virtual_scan_preset("farthest")->method, VirtualScanMethod::kFarthest);
  EXPECT_NEAR(virtual_scan_preset("slice")->max_z_m, 0.6, 1e-12);
  const auto bad = virtual_scan_preset("median");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("median"), std::string::npos);
}

TEST(VirtualScan, TheLinesBeforeAStepCrossedDuringTheScanGiveNoPoints) {
  // The base pitched 2 degrees up a step's edge over lines 100-149 and stood level before and
  // after: the lines before the crossing's end (< 150) were taken across it, and give nothing.
  Cloud c = scan_room(ScanPattern::kYawing, 3.0, 3.5, 0.4);
  const double deg = std::numbers::pi / 180.0;
  for (std::size_t l = 100; l < 150; ++l) {
    c.track[l].rotation =
        c.track[l].rotation * Eigen::AngleAxisd(2.0 * deg, Eigen::Vector3d::UnitY());
  }
  EXPECT_EQ(first_steady_line(c, 1.0 * deg), 150u);
  EXPECT_EQ(first_steady_line(c, 3.0 * deg), 0u);  // within the bound: every line
  EXPECT_EQ(first_steady_line(c, 0.0), 0u);        // 0: no check
  Scan2 all, steady;
  VirtualScanConfig cut;
  cut.max_tilt_change_rad = 1.0 * deg;
  make_virtual_scan(c, VirtualScanConfig{}, all);
  make_virtual_scan(c, cut, steady);
  EXPECT_EQ(all.points.size(), 360u);           // one per line
  EXPECT_EQ(steady.points.size(), 210u);        // lines 150-359
  make_virtual_scan(c, nearest_config(), all);  // the baselines see the same lines
  make_virtual_scan(c, nearest_config(cut), steady);
  EXPECT_LT(steady.points.size(), all.points.size() * 2 / 3);
  EXPECT_GT(steady.points.size(), 0u);
  // The reference itself tilted (on the step when the scan ended): the level lines before differ.
  for (std::size_t l = 300; l < c.track.size(); ++l) {
    c.track[l].rotation =
        c.track[l].rotation * Eigen::AngleAxisd(-2.0 * deg, Eigen::Vector3d::UnitX());
  }
  EXPECT_EQ(first_steady_line(c, 1.0 * deg), 300u);
  // Turning 30 degrees on a constant 3 degree slope: the base's up axis in the world stays put
  // (the tilt seen from the base would move by 1.6 degrees): nothing is cut.
  Cloud ramp = scan_room(ScanPattern::kYawing, 3.0, 3.5, 0.4);
  for (std::size_t l = 0; l < ramp.track.size(); ++l) {
    const double yaw = 30.0 * deg * static_cast<double>(l) / static_cast<double>(ramp.track.size());
    ramp.track[l].rotation =
        Eigen::Quaterniond(Eigen::AngleAxisd(3.0 * deg, Eigen::Vector3d::UnitY())) *
        Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  }
  EXPECT_EQ(first_steady_line(ramp, 1.0 * deg), 0u);
  Cloud empty;
  EXPECT_EQ(first_steady_line(empty, 1.0 * deg), 0u);
}

TEST(VirtualScan, EmptyCloudGivesAnEmptyScanAtTheOrigin) {
  Cloud c;
  c.origin.translation = {1.0, 2.0, 0.0};
  Scan2 s;
  s.points.resize(3);
  make_virtual_scan(c, VirtualScanConfig{}, s);
  EXPECT_TRUE(s.points.empty());
  EXPECT_NEAR(s.odometry.x, 1.0, 1e-12);
}

}  // namespace
}  // namespace yawscan::core::map2d
