// The mobility module's driver (core/reconstruct/path_follower.hpp): it turns on the spot, then
// drives to each waypoint within its speeds and ends at the goal; an echo in the corridor ahead
// stops it and is handed back as an obstacle where it lies; echoes beside it (a door's jamb),
// behind it or beyond the goal do not, nor anything while it turns on the spot.
#include "yawscan/core/reconstruct/path_follower.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace yawscan::core::reconstruct {
namespace {

constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

std::array<double, 8> no_echo() {
  std::array<double, 8> s;
  s.fill(kNone);
  return s;
}

TEST(PathFollower, TurnsOnTheSpotThenDrivesToTheGoal) {
  FollowerConfig c;
  PathFollower f(c);
  f.follow({{0, 0}, {2, 0}, {2, 2}});
  Pose2 p;  // at the origin, facing +x
  const auto sonar = no_echo();
  double nearest_corner = 1e9, turned_on_spot = 0.0;
  int steps = 0;
  for (; steps < 10000; ++steps) {
    const FollowCommand cmd = f.command(p, sonar);
    if (cmd.state == FollowState::kArrived) break;
    EXPECT_LE(std::abs(cmd.v_m_s), c.max_speed_m_s + 1e-12);
    EXPECT_LE(std::abs(cmd.omega_rad_s), c.max_turn_rad_s + 1e-12);
    EXPECT_GE(cmd.v_m_s, 0.0);
    if (cmd.state == FollowState::kTurning) {
      EXPECT_EQ(cmd.v_m_s, 0.0);
      turned_on_spot += cmd.omega_rad_s * c.period_s;
    }
    p.yaw_rad += cmd.omega_rad_s * c.period_s;
    p.x_m += cmd.v_m_s * c.period_s * std::cos(p.yaw_rad);
    p.y_m += cmd.v_m_s * c.period_s * std::sin(p.yaw_rad);
    nearest_corner = std::min(nearest_corner, std::hypot(p.x_m - 2.0, p.y_m));
  }
  ASSERT_TRUE(f.arrived());
  EXPECT_LE(std::hypot(p.x_m - 2.0, p.y_m - 2.0), c.goal_tolerance_m);
  EXPECT_LE(nearest_corner, c.waypoint_tolerance_m);
  // The corner's 90 deg, nearly all of it on the spot; 4 m at 0.3 m/s and a quarter turn at
  // 0.5 rad/s take about 16 s.
  EXPECT_NEAR(turned_on_spot, std::numbers::pi / 2, 0.1);
  EXPECT_LT(steps * c.period_s, 20.0);
  EXPECT_GT(steps * c.period_s, 4.0 / c.max_speed_m_s);
  // Arrived, it stands.
  const FollowCommand after = f.command(p, sonar);
  EXPECT_EQ(after.state, FollowState::kArrived);
  EXPECT_EQ(after.v_m_s, 0.0);
  EXPECT_EQ(after.omega_rad_s, 0.0);
}

TEST(PathFollower, AnEchoInTheWayStopsTheRobotAndIsHandedBack) {
  FollowerConfig c;
  PathFollower f(c);
  f.follow({{0, 0}, {3, 0}});
  auto sonar = no_echo();
  sonar[0] = 0.3;  // straight ahead, 0.6 m from the centre
  const FollowCommand stop = f.command({}, sonar);
  EXPECT_EQ(stop.state, FollowState::kBlocked);
  EXPECT_EQ(stop.v_m_s, 0.0);
  EXPECT_EQ(stop.omega_rad_s, 0.0);
  ASSERT_EQ(stop.obstacles.size(), 1u);
  EXPECT_NEAR(stop.obstacles[0].x(), c.sonar_rim_m + 0.3, 1e-12);
  EXPECT_NEAR(stop.obstacles[0].y(), 0.0, 1e-12);
  // Turned, the robot's own frame: the same echo lies ahead of it wherever it faces.
  const Eigen::Vector2d e = sonar_echo({1.0, 2.0, std::numbers::pi / 2}, 0, 0.3, c);
  EXPECT_NEAR(e.x(), 1.0, 1e-12);
  EXPECT_NEAR(e.y(), 2.0 + c.sonar_rim_m + 0.3, 1e-12);
  // Farther than the stop range: it drives on; once the echo is gone it drives again.
  sonar[0] = c.stop_range_m + 0.05;
  EXPECT_EQ(f.command({}, sonar).state, FollowState::kDriving);
  sonar[0] = 0.3;
  EXPECT_EQ(f.command({}, sonar).state, FollowState::kBlocked);
  EXPECT_EQ(f.command({}, no_echo()).state, FollowState::kDriving);
  // The 45 deg sonar sees something nearly ahead: in the corridor.
  sonar = no_echo();
  sonar[1] = 0.0;  // at (0.21, 0.21) from the centre: inside the half width
  EXPECT_EQ(f.command({}, sonar).state, FollowState::kBlocked);
}

TEST(PathFollower, EchoesBesideBehindOrBeyondTheGoalDoNotStopIt) {
  FollowerConfig c;
  PathFollower f(c);
  f.follow({{0, 0}, {3, 0}});
  auto sonar = no_echo();
  sonar[1] = 0.2;   // a door's jamb 0.35 m to the left
  sonar[7] = 0.2;   // and to the right
  sonar[4] = 0.02;  // right behind
  sonar[2] = 0.02;  // right beside
  EXPECT_EQ(f.command({}, sonar).state, FollowState::kDriving);
  // A wall 0.7 m ahead of the centre, the goal 0.3 m ahead: the robot stops at the goal anyway.
  PathFollower near(c);
  near.follow({{0, 0}, {0.3, 0}});
  sonar = no_echo();
  sonar[0] = 0.4;
  EXPECT_EQ(near.command({}, sonar).state, FollowState::kDriving);
  // The same wall with the goal beyond it: in the way.
  PathFollower far(c);
  far.follow({{0, 0}, {2.0, 0}});
  EXPECT_EQ(far.command({}, sonar).state, FollowState::kBlocked);
}

TEST(PathFollower, TurningOnTheSpotIgnoresTheSonar) {
  FollowerConfig c;
  PathFollower f(c);
  f.follow({{0, 0}, {-2, 0}});
  auto sonar = no_echo();
  sonar[0] = 0.05;  // something right in front, the way lies behind
  const FollowCommand cmd = f.command({}, sonar);
  EXPECT_EQ(cmd.state, FollowState::kTurning);
  EXPECT_EQ(cmd.v_m_s, 0.0);
  EXPECT_NEAR(std::abs(cmd.omega_rad_s), c.max_turn_rad_s, 1e-12);
  // No path, or a path of one point: nothing to do.
  PathFollower idle(c);
  EXPECT_EQ(idle.command({}, sonar).state, FollowState::kArrived);
  idle.follow({{0, 0}});
  EXPECT_TRUE(idle.arrived());
}

}  // namespace
}  // namespace yawscan::core::reconstruct
