// The scanner as configured: the mount's tilt and offsets, the servo speed that matches the LMS
// line rate, the dead reckoning's start; and the cloud pool's hand-off keeps every cloud.
#include "yawscan/daemon/scanner_setup.hpp"

#include <numbers>

#include <gtest/gtest.h>

#include "yawscan/daemon/cloud_pool.hpp"

namespace yawscan::daemon {
namespace {

TEST(ScannerSetup, TheServoSpeedMatchesTheLineRateUnlessTurnedOff) {
  config::YawscanConfig c;
  EXPECT_DOUBLE_EQ(scanning_speed_deg_s(c), 75.0);  // 1 deg per 1 deg line: 4.8 s a scan
  c.scanner.drive_step_deg = 2.0;
  EXPECT_DOUBLE_EQ(scanning_speed_deg_s(c), 150.0);  // 2.4 s
  c.lms.variant = config::LmsVariant::k180x05;       // interlaced: 37.5 lines/s
  EXPECT_DOUBLE_EQ(scanning_speed_deg_s(c), 75.0);
  c.lms.variant = config::LmsVariant::k100x025;
  EXPECT_DOUBLE_EQ(scanning_speed_deg_s(c), 37.5);
  c.scanner.match_drive_speed = false;
  c.servo.speed_deg_s = 42.0;
  EXPECT_DOUBLE_EQ(scanning_speed_deg_s(c), 42.0);
}

TEST(ScannerSetup, TheMountAppliesOffsetTiltAndBias) {
  config::ScannerConfig s;
  s.drive_x_m = 0.2;
  s.drive_z_m = 0.5;
  s.axis_roll_deg = 90.0 / 9.0;  // 10 deg about x
  s.lms_z_m = 0.1;
  s.range_bias_m = 0.03;
  s.pattern = config::ScanPatternName::kYawingTop;
  const core::ScannerMount m = scanner_mount(s);
  EXPECT_EQ(m.pattern, core::ScanPattern::kYawingTop);
  EXPECT_DOUBLE_EQ(m.range_bias_m, 0.03);
  // The axis (drive frame z) tilted by 10 deg about the base's x axis.
  const Eigen::Vector3d axis = m.drive_in_base.linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(axis.y(), -std::sin(10.0 * std::numbers::pi / 180.0), 1e-12);
  EXPECT_NEAR((m.drive_in_base.translation() - Eigen::Vector3d(0.2, 0, 0.5)).norm(), 0, 1e-12);
  // Beam 90 of a yawing-top fan points straight up the axis; a 1.03 m reading is 1 m.
  const Eigen::Vector3d p = core::point_in_drive(m, 0.0, std::numbers::pi / 2, 1.03);
  EXPECT_NEAR((p - Eigen::Vector3d(0, 0, 1.1)).norm(), 0, 1e-12);
}

TEST(ScannerSetup, DeadReckoningStartsAtTheConfiguredPose) {
  config::BaseConfig b;
  b.initial_x_m = 3.0;
  b.initial_y_m = -1.0;
  b.initial_yaw_deg = 90.0;
  const core::DeadReckoningConfig d = dead_reckoning_config(b);
  EXPECT_DOUBLE_EQ(d.initial.x_m, 3.0);
  EXPECT_DOUBLE_EQ(d.initial.y_m, -1.0);
  EXPECT_DOUBLE_EQ(d.initial.yaw_rad, std::numbers::pi / 2);
}

TEST(CloudPool, CloudsGoRoundWithoutLossAndComeBackEmpty) {
  CloudPool pool(3, 100, 10);
  std::vector<core::Cloud*> taken;
  for (int i = 0; i < 3; ++i) {
    core::Cloud* c = pool.acquire();
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(c->capacity(), 100u);
    taken.push_back(c);
  }
  EXPECT_EQ(pool.acquire(), nullptr);  // all in use
  core::CloudPoint p;
  taken[0]->push(p);
  pool.finish(taken[0]);
  pool.discard(taken[1]);  // stays on the assembler's side
  EXPECT_EQ(pool.acquire(), taken[1]);
  core::Cloud* done = pool.next_finished();
  ASSERT_EQ(done, taken[0]);
  EXPECT_EQ(pool.next_finished(), nullptr);
  pool.release(done);
  core::Cloud* again = pool.acquire();
  EXPECT_EQ(again, taken[0]);
  EXPECT_TRUE(again->empty());
  EXPECT_EQ(again->capacity(), 100u);
}

}  // namespace
}  // namespace yawscan::daemon
