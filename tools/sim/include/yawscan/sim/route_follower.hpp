// Drives a skid-steer base along a world::Route ("mapping while driving"): turns on the spot
// towards the next waypoint when the heading is far off, drives along the segment with a
// proportional heading correction otherwise, slows down to stop at each waypoint, waits its stop_s
// there, then goes on, loops or finishes. Pure: the true pose and the time come in as arguments.
#pragma once

#include <cstddef>

#include "yawscan/core/time.hpp"
#include "yawscan/sim/world/world.hpp"

namespace yawscan::sim {

struct RouteFollowerConfig {
  double max_accel_m_s2 = 0.5;        // commanded speed changes at most this fast
  double max_yaw_accel_rad_s2 = 1.5;  // commanded turn rate changes at most this fast
  double turn_on_spot_rad = 0.5;      // heading error above which it stops and turns on the spot
  double aligned_rad = 0.02;          // ... until the error is below this, then it drives
  double heading_gain = 2.0;          // 1/s: turn rate = gain x heading error while driving
  double lookahead_m = 0.5;           // the cross-track error is corrected over this distance
  double arrive_m = 0.01;             // a waypoint is reached this close (along the segment)
  double creep_m_s = 0.03;            // the least speed while driving (the final approach)
};

// The true state the follower steers by.
struct RoutePose {
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
  double v_m_s = 0.0, omega_rad_s = 0.0;  // the base's actual speeds: commands ramp from them
};

struct RouteCommand {
  double v_m_s = 0.0;
  double omega_rad_s = 0.0;
};

class RouteFollower {
 public:
  enum class Phase { kTurning, kDriving, kStopped, kDone };

  // Speeds and turn rates are limited by route.speed_m_s and route.turn_rad_s.
  explicit RouteFollower(world::Route route, RouteFollowerConfig config = {});

  // The command for the base now; call at the base's tick (the first call starts the route from
  // `pose`). Times must not go backwards.
  RouteCommand update(core::MonoTime now, const RoutePose& pose);

  bool done() const { return phase_ == Phase::kDone; }
  Phase phase() const { return phase_; }
  std::size_t target() const { return target_; }    // the waypoint driven to or waited at
  std::size_t reached() const { return reached_; }  // waypoints reached so far, all laps
  std::size_t laps() const { return laps_; }        // completed loops of a looping route
  const world::Route& route() const { return route_; }

 private:
  void arrive(core::MonoTime now);
  void advance();

  world::Route route_;
  RouteFollowerConfig config_;
  Phase phase_ = Phase::kTurning;
  bool started_ = false;
  core::MonoTime last_{};
  core::MonoTime stop_until_{};
  double from_x_ = 0.0, from_y_ = 0.0;  // the segment's start: the previous waypoint
  std::size_t target_ = 0;
  std::size_t reached_ = 0;
  std::size_t laps_ = 0;
};

}  // namespace yawscan::sim
