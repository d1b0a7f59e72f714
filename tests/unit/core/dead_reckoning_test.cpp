// DeadReckoning: heading from the gyro, distance from the wheels, bias learned standing still.
#include "yawscan/core/dead_reckoning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace yawscan::core {
namespace {

constexpr double kPi = std::numbers::pi;

MonoTime at(double s) { return mono_from_ns(static_cast<std::int64_t>(s * 1e9)); }

// A skid-steer base driving (v, omega) for `seconds`, sampled as the real base sends: wheels at
// 100 Hz, gyro at 200 Hz with `bias` and noise; `slip` scales the wheel-derived turn (skidding).
struct Drive {
  double x = 0, y = 0, yaw = 0, left = 0, right = 0, t = 0;
  double track = 0.6, bias = 0.0, noise = 0.0, slip = 1.0;
  std::mt19937 rng{7};
  void run(DeadReckoning& dr, double v, double omega, double seconds) {
    std::normal_distribution<double> n(0.0, 1.0);
    const double dt = 0.001;
    for (int i = 0; i < static_cast<int>(seconds / dt); ++i) {
      t += dt;
      left += (v - omega * track / 2 * slip) * dt;
      right += (v + omega * track / 2 * slip) * dt;
      const double mid = yaw + 0.5 * omega * dt;
      x += v * std::cos(mid) * dt;
      y += v * std::sin(mid) * dt;
      yaw += omega * dt;
      const long ms = std::lround(t * 1000);
      if (ms % 5 == 0) dr.add_gyro(at(t), omega + bias + noise * n(rng));
      if (ms % 10 == 0) dr.add_wheels(at(t), left, right);
    }
  }
};

TEST(DeadReckoning, FollowsACircleFromWheelsAndGyro) {
  DeadReckoning dr;
  Drive d;
  d.run(dr, 0.5, 0.4, 2 * kPi / 0.4);  // one full circle of radius 1.25 m
  EXPECT_NEAR(dr.pose().x_m, d.x, 0.01);
  EXPECT_NEAR(dr.pose().y_m, d.y, 0.01);
  EXPECT_NEAR(dr.pose().yaw_rad, d.yaw, 0.005);
  EXPECT_NEAR(dr.distance_m(), 0.5 * 2 * kPi / 0.4, 0.01);
}

TEST(DeadReckoning, TrustsTheGyroWhenTheWheelsSkid) {
  DeadReckoning dr;
  Drive d;
  d.slip = 1.6;  // the wheels claim a much sharper turn than the base makes
  d.run(dr, 0.3, 0.5, 3.0);
  EXPECT_NEAR(dr.pose().yaw_rad, d.yaw, 0.005);
  EXPECT_NEAR(dr.pose().x_m, d.x, 0.01);
  EXPECT_NEAR(dr.pose().y_m, d.y, 0.01);
}

TEST(DeadReckoning, LearnsTheGyroBiasWhileStandingStill) {
  DeadReckoning dr;
  Drive d;
  d.bias = 0.01;  // 0.57 deg/s: 34 deg of heading error per minute if not removed
  d.noise = 0.002;
  d.run(dr, 0.0, 0.0, 10.0);
  EXPECT_NEAR(dr.gyro_bias(), 0.01, 0.001);
  EXPECT_NEAR(dr.pose().yaw_rad, 0.0, 0.02);  // standing still does not turn
  const double yaw_before = dr.pose().yaw_rad;
  d.run(dr, 0.5, 0.0, 20.0);  // 10 m straight on
  EXPECT_NEAR(dr.pose().yaw_rad - yaw_before, 0.0, 0.03);
}

TEST(DeadReckoning, FallsBackToWheelHeadingWithoutTheGyro) {
  DeadReckoning dr;
  Drive d;
  // Only wheels: the run below never feeds the gyro.
  const double dt = 0.01;
  for (int i = 1; i <= 300; ++i) {
    d.left += (0.4 - 0.3 * 0.3) * dt;
    d.right += (0.4 + 0.3 * 0.3) * dt;
    dr.add_wheels(at(i * dt), d.left, d.right);
  }
  EXPECT_NEAR(dr.pose().yaw_rad, 0.3 * (3.0 - dt), 1e-9);  // the first sample only starts it
}

TEST(DeadReckoning, StartsAtTheConfiguredInitialPose) {
  DeadReckoningConfig config;
  config.initial = {2.0, -1.0, 0.5};
  config.initial_z_m = 0.3;
  DeadReckoning dr(config);
  EXPECT_EQ(dr.pose().x_m, 2.0);
  EXPECT_EQ(dr.pose().y_m, -1.0);
  EXPECT_EQ(dr.pose().yaw_rad, 0.5);
  EXPECT_EQ(dr.z_m(), 0.3);
  const StampedPose p = dr.pose3();
  EXPECT_LT((p.translation - Eigen::Vector3d(2.0, -1.0, 0.3)).norm(), 1e-15);
  EXPECT_LT(p.rotation.angularDistance(
                Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()))),
            1e-15);
  // From there, with the gyro, a circle continues from the initial heading.
  Drive d;
  d.x = 2.0;
  d.y = -1.0;
  d.yaw = 0.5;
  d.run(dr, 0.5, 0.4, 3.0);
  EXPECT_NEAR(dr.pose().x_m, d.x, 0.01);
  EXPECT_NEAR(dr.pose().y_m, d.y, 0.01);
  EXPECT_NEAR(dr.pose().yaw_rad, d.yaw, 0.005);
  EXPECT_EQ(dr.z_m(), 0.3);  // level ground
}

TEST(DeadReckoning, StartsAtTheConfiguredHeadingWithoutTheGyroToo) {
  DeadReckoningConfig config;
  config.initial = {1.0, 1.0, kPi / 2};
  DeadReckoning dr(config);
  dr.add_wheels(at(0.0), 0.0, 0.0);
  dr.add_wheels(at(1.0), 2.0, 2.0);  // 2 m straight on, heading +y
  EXPECT_NEAR(dr.pose().x_m, 1.0, 1e-12);
  EXPECT_NEAR(dr.pose().y_m, 3.0, 1e-12);
}

TEST(DeadReckoning, DescendingANoseDownSlopeLowersZByDistanceTimesSinPitch) {
  DeadReckoning dr;
  const double pitch = 0.1;  // nose down
  dr.add_incline(at(0.0), pitch, 0.0);
  for (int i = 0; i <= 100; ++i) dr.add_wheels(at(0.01 * i), 0.02 * i, 0.02 * i);  // 2 m
  EXPECT_NEAR(dr.z_m(), -2.0 * std::sin(pitch), 1e-12);
  EXPECT_NEAR(dr.pose().x_m, 2.0 * std::cos(pitch), 1e-12);
  EXPECT_NEAR(dr.pose().y_m, 0.0, 1e-12);
  EXPECT_NEAR(dr.distance_m(), 2.0, 1e-12);  // along the slope
  EXPECT_DOUBLE_EQ(dr.pitch_rad(), pitch);
  // Uphill (nose up) it climbs.
  dr.add_incline(at(1.0), -0.2, 0.0);
  dr.add_wheels(at(1.1), 3.0, 3.0);  // 1 m more
  EXPECT_NEAR(dr.z_m(), -2.0 * std::sin(pitch) + std::sin(0.2), 1e-12);
}

TEST(DeadReckoning, RollDoesNotChangeTheHeightAndAnInvalidInclineIsIgnored) {
  DeadReckoning dr;
  dr.add_incline(at(0.0), 0.0, 0.3);
  dr.add_incline(at(0.0), 0.5, 0.5, false);  // invalid: ignored
  EXPECT_EQ(dr.pitch_rad(), 0.0);
  EXPECT_EQ(dr.roll_rad(), 0.3);
  dr.add_wheels(at(0.0), 0.0, 0.0);
  dr.add_wheels(at(1.0), 1.0, 1.0);
  EXPECT_EQ(dr.z_m(), 0.0);
  EXPECT_NEAR(dr.pose().x_m, 1.0, 1e-12);
}

TEST(DeadReckoning, Pose3IsRzRyRxAndDrivingMovesAlongItsXAxis) {
  DeadReckoningConfig config;
  config.initial = {0.5, 0.25, 0.7};
  DeadReckoning dr(config);
  const double pitch = 0.15, roll = -0.2;
  dr.add_incline(at(0.0), pitch, roll);
  dr.add_wheels(at(0.0), 0.0, 0.0);
  const StampedPose before = dr.pose3();
  const Eigen::Quaterniond want(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  EXPECT_LT(before.rotation.angularDistance(want), 1e-12);
  // The body's x axis points down the slope for pitch > 0.
  EXPECT_LT((before.rotation * Eigen::Vector3d::UnitX()).z(), 0.0);
  dr.add_wheels(at(0.5), 1.5, 1.5);  // straight on: no gyro, equal wheels
  const StampedPose after = dr.pose3();
  EXPECT_EQ(after.time, at(0.5));
  EXPECT_EQ(after.time, dr.time());
  EXPECT_LT(
      (after.translation - before.translation - 1.5 * (want * Eigen::Vector3d::UnitX())).norm(),
      1e-12);
  EXPECT_LT(after.rotation.angularDistance(want), 1e-12);
}

}  // namespace
}  // namespace yawscan::core
