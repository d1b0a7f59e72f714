// WorldScene: an LMS beam cast from the scanner's true pose at the beam's time, through the
// mount and the drive angle, into a world — against distances worked out by hand in a room.
#include "yawscan/sim/world_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "yawscan/sim/world/world_loader.hpp"

namespace yawscan::sim {
namespace {

// A 4 x 3 m room (walls 0.1 m thick, centred on the lines x = 0, 4 and y = 0, 3), 2.5 m high.
world::World room() {
  auto w = world::load_world_text(R"(
name: room
ceiling_z: 2.5
walls:
  - points: [[0, 0], [4, 0], [4, 3], [0, 3]]
    closed: true
    height: 2.5
    thickness: 0.1
)",
                                  "room");
  EXPECT_TRUE(w) << (w ? "" : w.error().message);
  return *w;
}

struct Fixture {
  world::World w = room();
  world::RayCaster caster{w};
  ScannerTruth truth;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  double drive_deg = 0.0;
  Fixture() {
    base.translation() = Eigen::Vector3d(1.0, 1.0, 0.0);
    truth.mount.drive_in_base.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);
    truth.base_pose = [this](core::MonoTime) { return std::optional<Eigen::Isometry3d>(base); };
    truth.drive_deg = [this](core::MonoTime) { return std::optional<double>(drive_deg); };
  }
  WorldScene scene(double sigma = 0.0) {
    world::BeamModelConfig c;
    c.range_sigma_m = sigma;
    c.mixed_pixels = false;
    return WorldScene(caster, world::BeamModel(c, 7), truth);
  }
};

TEST(WorldScene, ABeamAtNinetyDegreesHitsTheWallTheDriveFaces) {
  Fixture f;
  auto scene = f.scene();
  // Drive at 0: the fan's horizontal beam looks along +x, to the wall at x = 4 - 0.05.
  EXPECT_NEAR(*scene.range(0.0, 90.0, 80.0), 2.95, 1e-6);
  f.drive_deg = 90.0;  // now along +y, to the wall at y = 3 - 0.05
  EXPECT_NEAR(*scene.range(0.0, 90.0, 80.0), 1.95, 1e-6);
  f.drive_deg = 180.0;  // along -x, to x = 0.05
  EXPECT_NEAR(*scene.range(0.0, 90.0, 80.0), 0.95, 1e-6);
}

TEST(WorldScene, TheVerticalFanSeesFloorAndCeiling) {
  Fixture f;
  auto scene = f.scene();
  EXPECT_NEAR(*scene.range(0.0, 0.0, 80.0), 1.0, 1e-6);    // straight down, 1 m above the floor
  EXPECT_NEAR(*scene.range(0.0, 180.0, 80.0), 1.5, 1e-6);  // straight up to the ceiling at 2.5
  // 45 deg below the horizon towards +x: the floor at 1 m below, 1 m ahead.
  EXPECT_NEAR(*scene.range(0.0, 45.0, 80.0), std::sqrt(2.0), 1e-6);
}

TEST(WorldScene, TheBasePoseMovesAndTurnsTheScanner) {
  Fixture f;
  f.base =
      Eigen::Translation3d(2.0, 1.5, 0.0) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  auto scene = f.scene();
  EXPECT_NEAR(*scene.range(0.0, 90.0, 80.0), 1.45, 1e-6);  // the robot faces +y
}

TEST(WorldScene, NoiseHasTheConfiguredSpreadAndBeyondMaxRangeIsNoReturn) {
  Fixture f;
  auto scene = f.scene(0.01);
  double sum = 0, sum2 = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double r = *scene.range(0.0, 90.0, 80.0) - 2.95;
    sum += r;
    sum2 += r * r;
  }
  const double sigma = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(sigma, 0.01, 0.001);
  EXPECT_FALSE(scene.range(0.0, 90.0, 2.0));  // the wall at 2.95 m is beyond a 2 m max range
  EXPECT_EQ(scene.unknown_pose(), 0u);
}

TEST(WorldScene, IntensityIsReported) {
  Fixture f;
  auto scene = f.scene();
  const auto e = scene.echo(0.0, 90.0, 80.0);
  ASSERT_TRUE(e);
  EXPECT_GT(e->intensity, 0.0);
  EXPECT_LE(e->intensity, 1.0);
}

}  // namespace
}  // namespace yawscan::sim
