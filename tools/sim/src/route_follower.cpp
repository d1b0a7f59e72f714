// RouteFollower (see header).
#include "yawscan/sim/route_follower.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace yawscan::sim {

namespace {

double approach(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}

double wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

}  // namespace

RouteFollower::RouteFollower(world::Route route, RouteFollowerConfig config)
    : route_(std::move(route)), config_(config) {
  if (route_.waypoints.empty()) phase_ = Phase::kDone;
}

void RouteFollower::arrive(core::MonoTime now) {
  phase_ = Phase::kStopped;
  ++reached_;
  const double stop_s = std::max(0.0, route_.waypoints[target_].stop_s);
  stop_until_ =
      now + std::chrono::duration_cast<core::Nanos>(std::chrono::duration<double>(stop_s));
}

void RouteFollower::advance() {
  from_x_ = route_.waypoints[target_].xy.x();
  from_y_ = route_.waypoints[target_].xy.y();
  if (target_ + 1 < route_.waypoints.size()) {
    ++target_;
  } else if (route_.loop) {
    target_ = 0;
    ++laps_;
  } else {
    phase_ = Phase::kDone;
    return;
  }
  phase_ = Phase::kTurning;
}

RouteCommand RouteFollower::update(core::MonoTime now, const RoutePose& pose) {
  if (!started_) {
    started_ = true;
    last_ = now;
    from_x_ = pose.x_m;
    from_y_ = pose.y_m;
  }
  const double dt = std::clamp(core::to_seconds(now - last_), 0.0, 0.1);
  last_ = now;
  const double v_max = std::max(0.0, route_.speed_m_s);
  const double w_max = std::max(0.0, route_.turn_rad_s);

  double v_want = 0.0, w_want = 0.0;
  if (phase_ == Phase::kStopped && now >= stop_until_) advance();
  if (phase_ == Phase::kTurning || phase_ == Phase::kDriving) {
    const Eigen::Vector2d a(from_x_, from_y_);
    const Eigen::Vector2d seg = route_.waypoints[target_].xy - a;
    const double length = seg.norm();
    const Eigen::Vector2d rel = Eigen::Vector2d(pose.x_m, pose.y_m) - a;
    const Eigen::Vector2d u = length > 1e-9
                                  ? Eigen::Vector2d(seg / length)
                                  : Eigen::Vector2d(std::cos(pose.yaw_rad), std::sin(pose.yaw_rad));
    const double remaining = length - rel.dot(u);
    if (remaining <= config_.arrive_m) {
      arrive(now);
    } else {
      // Heading along the segment, bent towards it by the cross-track error (left positive).
      const double cross = u.x() * rel.y() - u.y() * rel.x();
      const double heading =
          std::atan2(u.y(), u.x()) - std::atan(cross / std::max(config_.lookahead_m, 1e-3));
      const double err = wrap(heading - pose.yaw_rad);
      if (phase_ == Phase::kDriving && std::abs(err) > config_.turn_on_spot_rad) {
        phase_ = Phase::kTurning;
      }
      if (phase_ == Phase::kTurning && std::abs(err) < config_.aligned_rad &&
          std::abs(pose.omega_rad_s) < 2.0 * config_.aligned_rad * config_.heading_gain) {
        phase_ = Phase::kDriving;
      }
      if (phase_ == Phase::kTurning) {
        // On the spot, braking in time to stop at the heading.
        const double brake = std::sqrt(2.0 * config_.max_yaw_accel_rad_s2 * std::abs(err));
        w_want = std::copysign(std::min(w_max, brake), err);
      } else {
        w_want = std::clamp(config_.heading_gain * err, -w_max, w_max);
        const double brake = std::sqrt(2.0 * config_.max_accel_m_s2 * remaining);
        v_want = std::max(config_.creep_m_s, std::min(v_max, brake)) * std::max(0.0, std::cos(err));
        v_want = std::min(v_want, v_max);
      }
    }
  }
  // Ramp from what the base does now, so an emergency stop or a lagging base is picked up.
  RouteCommand c;
  c.v_m_s = approach(pose.v_m_s, v_want, config_.max_accel_m_s2 * dt);
  c.omega_rad_s = approach(pose.omega_rad_s, w_want, config_.max_yaw_accel_rad_s2 * dt);
  return c;
}

}  // namespace yawscan::sim
