// RouteFollower driving the base model (no odometry errors) around routes: every waypoint of a
// square reached within 5 cm and stopped at, limits respected, finishing or looping.
#include "yawscan/sim/route_follower.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "yawscan/sim/base_model.hpp"

namespace yawscan::sim {
namespace {

world::Route square(bool loop) {
  world::Route r;
  r.waypoints = {{{2.0, 0.0}, 0.5}, {{2.0, 2.0}, 0.5}, {{0.0, 2.0}, 0.5}, {{0.0, 0.0}, 0.5}};
  r.speed_m_s = 0.4;
  r.turn_rad_s = 0.6;
  r.loop = loop;
  return r;
}

BaseSimConfig perfect_base() {
  BaseSimConfig c;
  OdometryErrorConfig& o = c.odometry;
  o.left_scale = o.right_scale = o.slip_per_rad_s = o.gyro_scale = 0.0;
  o.step_wheel_spin = o.step_body_drag = o.step_gyro_rad_per_m = 0.0;
  c.gyro_bias_rad_s = 0.0;
  return c;
}

struct DriveResult {
  std::vector<Eigen::Vector2d> stops;  // where the base stood still at each waypoint
  std::vector<std::size_t> stop_targets;
  double max_v = 0, max_w = 0, max_dv = 0, max_dw = 0;
  bool done = false;
  double seconds = 0;
};

DriveResult drive(RouteFollower& f, BaseModel& m, double max_s) {
  DriveResult run;
  const double dt = 0.001;
  core::MonoTime t = core::mono_from_ns(1'000'000'000);
  RouteCommand last{};
  bool recorded = false;
  for (int i = 0; i < static_cast<int>(max_s / dt); ++i) {
    t += std::chrono::milliseconds(1);
    const BasePose& p = m.pose();
    const RouteCommand c = f.update(t, {p.x_m, p.y_m, p.yaw_rad, p.v_m_s, p.omega_rad_s});
    m.step(t, dt, c.v_m_s, c.omega_rad_s);
    run.max_v = std::max(run.max_v, std::abs(c.v_m_s));
    run.max_w = std::max(run.max_w, std::abs(c.omega_rad_s));
    run.max_dv = std::max(run.max_dv, std::abs(c.v_m_s - last.v_m_s) / dt);
    run.max_dw = std::max(run.max_dw, std::abs(c.omega_rad_s - last.omega_rad_s) / dt);
    last = c;
    const bool still = std::abs(m.pose().v_m_s) < 1e-9 && std::abs(m.pose().omega_rad_s) < 1e-9;
    if (f.phase() == RouteFollower::Phase::kStopped && still && !recorded) {
      run.stops.emplace_back(m.pose().x_m, m.pose().y_m);
      run.stop_targets.push_back(f.target());
      recorded = true;
    }
    if (f.phase() != RouteFollower::Phase::kStopped) recorded = false;
    if (f.done()) {
      run.done = true;
      run.seconds = i * dt;
      break;
    }
  }
  return run;
}

TEST(RouteFollower, ReachesEveryWaypointOfASquareWithin5cmStopsThereAndFinishes) {
  const world::Route route = square(false);
  RouteFollower f(route);
  BaseModel m(perfect_base());
  const DriveResult run = drive(f, m, 120.0);
  ASSERT_TRUE(run.done) << "the route did not finish in 120 s";
  ASSERT_EQ(run.stops.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(run.stop_targets[i], i);
    const double miss = (run.stops[i] - route.waypoints[i].xy).norm();
    EXPECT_LT(miss, 0.05) << "waypoint " << i << " missed by " << miss << " m";
    std::printf("waypoint %zu: stopped %.1f mm from it\n", i, miss * 1000.0);
  }
  EXPECT_EQ(f.reached(), 4u);
  EXPECT_LE(run.max_v, route.speed_m_s + 1e-9);
  EXPECT_LE(run.max_w, route.turn_rad_s + 1e-9);
  EXPECT_LE(run.max_dv, RouteFollowerConfig{}.max_accel_m_s2 + 1e-6);
  EXPECT_LE(run.max_dw, RouteFollowerConfig{}.max_yaw_accel_rad_s2 + 1e-6);
  // 8 m at 0.4 m/s, three quarter turns at 0.6 rad/s, four stops: well under a minute.
  std::printf("square of 2 m done in %.1f s\n", run.seconds);
  EXPECT_GT(run.seconds, 8.0 / 0.4);
  EXPECT_LT(run.seconds, 45.0);
  // Once done it commands nothing and stays put.
  const BasePose end = m.pose();
  EXPECT_NEAR(end.x_m, 0.0, 0.05);
  EXPECT_NEAR(end.y_m, 0.0, 0.05);
}

TEST(RouteFollower, TurnsOnTheSpotWhenTheWaypointIsBehind) {
  world::Route route;
  route.waypoints = {{{-1.0, 0.0}, 0.0}};
  RouteFollower f(route);
  BaseModel m(perfect_base());
  core::MonoTime t{};
  double max_travel_while_turning = 0.0;
  for (int i = 0; i < 20000 && !f.done(); ++i) {
    t += std::chrono::milliseconds(1);
    const BasePose& p = m.pose();
    const RouteCommand c = f.update(t, {p.x_m, p.y_m, p.yaw_rad, p.v_m_s, p.omega_rad_s});
    if (f.phase() == RouteFollower::Phase::kTurning) {
      max_travel_while_turning = std::max(max_travel_while_turning, std::hypot(p.x_m, p.y_m));
      EXPECT_LE(std::abs(c.v_m_s), 1e-9);
    }
    m.step(t, 0.001, c.v_m_s, c.omega_rad_s);
  }
  ASSERT_TRUE(f.done());
  EXPECT_LT(max_travel_while_turning, 1e-6);
  EXPECT_NEAR(std::abs(std::remainder(m.pose().yaw_rad, 2 * std::numbers::pi)), std::numbers::pi,
              0.05);
  EXPECT_NEAR(m.pose().x_m, -1.0, 0.05);
}

TEST(RouteFollower, ALoopingRouteStartsOverAndNeverFinishes) {
  RouteFollower f(square(true));
  BaseModel m(perfect_base());
  const DriveResult run = drive(f, m, 100.0);
  EXPECT_FALSE(run.done);
  EXPECT_GE(f.laps(), 1u);
  EXPECT_GE(f.reached(), 5u);
  for (std::size_t i = 0; i < run.stops.size(); ++i) {
    const double miss = (run.stops[i] - square(true).waypoints[run.stop_targets[i]].xy).norm();
    EXPECT_LT(miss, 0.05) << "stop " << i;
  }
}

TEST(RouteFollower, AnEmptyRouteIsDoneAtOnce) {
  RouteFollower f(world::Route{});
  EXPECT_TRUE(f.done());
  const RouteCommand c = f.update(core::MonoTime{}, {});
  EXPECT_EQ(c.v_m_s, 0.0);
  EXPECT_EQ(c.omega_rad_s, 0.0);
}

}  // namespace
}  // namespace yawscan::sim
