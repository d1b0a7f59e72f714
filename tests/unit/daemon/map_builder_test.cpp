// MapBuilder: the 2D mapping path from synthetic 3D scans of a room (tests/unit/core/
// synthetic_room.hpp) taken while the robot moves: virtual scans, segments, SLAM steps.
#include "yawscan/daemon/map_builder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "../core/synthetic_room.hpp"

namespace yawscan::daemon {
namespace {

using core::map2d::Pose2;

// Distance of a world point to the room's nearest wall (x = 0, 10; y = 0, 8).
double off_wall(const Eigen::Vector2d& p) { return core::test::wall_distance(p); }

core::Cloud cloud_at(std::uint64_t index, double x, double y, double yaw) {
  core::Cloud c =
      core::test::scan_room(core::ScanPattern::kYawingTop, x, y, yaw, index,
                            1'000'000'000 + static_cast<std::int64_t>(index) * 2'400'000'000);
  // A pose track from the previous scan's pose to this one, one per line (as the daemon's).
  return c;
}

TEST(MapBuilder, ScansWhileDrivingMapTheRoomsWalls) {
  // From 2 to 3.75 m east: the east wall stays visible above the table (in the height band) from
  // everywhere on the way; closer to the table it would hide the wall (and be the farthest point).
  MapBuilder builder(MapBuilderOptions{});
  for (std::uint64_t k = 0; k < 8; ++k) {
    const double x = 2.0 + 0.25 * static_cast<double>(k);
    const MapStep step = builder.add_cloud(cloud_at(k, x, 4.0, 0.05 * static_cast<double>(k)));
    EXPECT_EQ(step.scan, k);
    EXPECT_EQ(step.points, 360u);
    EXPECT_GE(step.segments, 4u) << "scan " << k;
    EXPECT_GE(builder.max_step_ms(), step.extract_ms + step.slam_ms);  // virtual scan included
  }
  const core::map2d::LineMap& map = builder.map();
  ASSERT_EQ(map.path.size(), 8u);
  EXPECT_EQ(builder.scans().size(), 8u);
  EXPECT_NEAR(map.path.back().estimate.x, 3.75, 0.02);
  EXPECT_NEAR(map.path.back().estimate.y, 4.0, 0.02);
  // Four walls (the table hides nothing from the farthest-point scan); each feature on a wall.
  ASSERT_GE(map.features.size(), 4u);
  double length = 0.0;
  for (const auto& f : map.features) {
    EXPECT_LT(off_wall(f.end0()), 0.03) << f.end0().transpose();
    EXPECT_LT(off_wall(f.end1()), 0.03) << f.end1().transpose();
    length += f.length();
  }
  EXPECT_GT(length, 0.8 * 36.0);  // of the 36 m of wall
  EXPECT_GT(map.matched, 0u);
  EXPECT_GT(builder.max_step_ms(), 0.0);

  // Published: the features seen at least twice; the rest are counted as tentative (no objects:
  // the options' virtual scan does not mark any, core::map2d's default).
  const core::map2d::LineMap published = builder.published();
  EXPECT_EQ(builder.objects(), 0u);
  EXPECT_EQ(published.features.size() + builder.tentative() + builder.objects(),
            map.features.size());
  EXPECT_GE(published.features.size(), 4u);
  for (const auto& f : published.features) EXPECT_GE(f.observations, 2);
  EXPECT_EQ(published.path.size(), map.path.size());
  EXPECT_EQ(published.matched, map.matched);
}

TEST(MapBuilder, OneNewFeatureIsTentativeUntilSeenAgain) {
  // A wall seen in one scan only stays in the filter but out of the published map; with
  // min_observations 1 it is published at once.
  MapBuilder builder(MapBuilderOptions{});
  builder.add_cloud(cloud_at(0, 2.0, 4.0, 0.0));
  EXPECT_TRUE(builder.published().features.empty());
  EXPECT_EQ(builder.tentative(), builder.map().features.size());
  EXPECT_GE(builder.tentative(), 4u);
  builder.add_cloud(cloud_at(1, 2.25, 4.0, 0.05));
  EXPECT_GE(builder.published().features.size(), 4u);

  MapBuilderOptions at_once;
  at_once.min_observations = 1;
  MapBuilder eager(at_once);
  eager.add_cloud(cloud_at(0, 2.0, 4.0, 0.0));
  EXPECT_EQ(eager.published().features.size(), eager.map().features.size());
  EXPECT_EQ(eager.tentative(), 0u);
}

TEST(MapBuilder, TheTracksTiltRaisesTheProcessNoiseOnAStep) {
  MapBuilderOptions options;
  options.slam.odometry.k_tilt_m2_per_rad = 0.03;
  MapBuilder level(options), step(options);
  for (MapBuilder* b : {&level, &step}) b->add_cloud(cloud_at(0, 2.0, 4.0, 0.0));
  core::Cloud c = cloud_at(1, 2.25, 4.0, 0.05);
  level.add_cloud(c);
  // The same scan with the base pitching over a step while it was taken (the inclinometer's
  // pitch in the track's rotations; the points and the planar poses are the same).
  ASSERT_GT(c.track.size(), 2u);
  for (std::size_t i = 0; i < c.track.size(); ++i) {
    const double pitch = 0.2 * std::sin(std::numbers::pi * static_cast<double>(i) /
                                        static_cast<double>(c.track.size() - 1));
    c.track[i].rotation = c.track[i].rotation * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY());
  }
  const MapStep tilted = step.add_cloud(c);
  EXPECT_GE(tilted.matched, 4);
  const Eigen::Matrix3d a = level.map().path.back().cov, b = step.map().path.back().cov;
  EXPECT_GT(b.trace(), 1.2 * a.trace()) << a << "\n" << b;
  EXPECT_NEAR(step.map().path.back().estimate.x, 2.25, 0.02);
}

TEST(MapBuilder, OptionsFollowTheConfiguration) {
  config::YawscanConfig c;
  c.base.track_m = 0.7;
  c.map2d.virtual_scan = config::VirtualScanName::kSlice;
  c.map2d.wheel_noise_m2_per_m = 0.001;
  c.map2d.overlay_scans = false;
  c.map2d.farthest_band_sigmas = 4.5;
  c.map2d.farthest_min_top_m = 1.7;
  c.map2d.min_observations = 4;
  c.map2d.farthest_drop_overhangs = false;
  c.map2d.step_noise_m2_per_rad = 0.05;
  c.map2d.tilt_deadband_deg = 0.5;
  c.map2d.max_tilt_change_deg = 2.0;
  c.map2d.segment_heading_sigma_deg = 0.3;
  c.map2d.faces_have_sides = false;
  MapBuilderOptions o = map_builder_options(c);
  EXPECT_FALSE(o.slam.faces_have_sides);
  EXPECT_TRUE(map_builder_options(config::YawscanConfig{}).slam.faces_have_sides);
  EXPECT_NEAR(o.virtual_scan.max_tilt_change_rad, 2.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(o.slam.segment_heading_sigma_rad, 0.3 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_FALSE(o.virtual_scan.farthest_drop_overhangs);
  EXPECT_TRUE(map_builder_options(config::YawscanConfig{}).virtual_scan.farthest_drop_overhangs);
  EXPECT_NEAR(o.slam.odometry.k_tilt_m2_per_rad, 0.05, 1e-12);
  EXPECT_NEAR(o.slam.odometry.tilt_deadband_rad, 0.5 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(o.virtual_scan.farthest_band_sigmas, 4.5, 1e-12);
  EXPECT_NEAR(o.virtual_scan.farthest_min_top_m, 1.7, 1e-12);
  EXPECT_EQ(o.min_observations, 4);
  EXPECT_EQ(o.virtual_scan.method, core::map2d::VirtualScanMethod::kNearest);
  EXPECT_NEAR(o.virtual_scan.min_z_m, 0.4, 1e-12);
  EXPECT_NEAR(o.slam.odometry.wheelbase_m, 0.7, 1e-12);
  EXPECT_NEAR(o.slam.odometry.k_left, 0.001, 1e-12);
  EXPECT_FALSE(o.keep_scans);
  c.map2d.wheelbase_m = 0.5;
  EXPECT_NEAR(map_builder_options(c).slam.odometry.wheelbase_m, 0.5, 1e-12);
}

TEST(MapBuilder, AnEmptyScanIsAStepWithoutSegments) {
  MapBuilder builder(MapBuilderOptions{});
  core::map2d::Scan2 scan;
  scan.index = 3;
  scan.odometry = Pose2{1.0, 2.0, 0.3};
  const std::vector<Pose2> odometry{{0.5, 1.0, 0.1}, {0.8, 1.5, 0.2}};
  const MapStep step = builder.add_scan(scan, odometry);
  EXPECT_EQ(step.segments, 0u);
  ASSERT_EQ(builder.map().path.size(), 1u);
  EXPECT_TRUE(builder.map().features.empty());
}

}  // namespace
}  // namespace yawscan::daemon
