#include "yawscan/core/reconstruct/path_follower.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace yawscan::core::reconstruct {

namespace {

double wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

}  // namespace

const char* to_string(FollowState s) {
  switch (s) {
    case FollowState::kTurning:
      return "turning";
    case FollowState::kDriving:
      return "driving";
    case FollowState::kBlocked:
      return "blocked";
    default:
      return "arrived";
  }
}

Eigen::Vector2d sonar_echo(const Pose2& pose, int i, double range_m, const FollowerConfig& c) {
  const double a = pose.yaw_rad + 2.0 * std::numbers::pi * i / std::max(c.sonars, 1);
  const Eigen::Vector2d u(std::cos(a), std::sin(a));
  return Eigen::Vector2d(pose.x_m, pose.y_m) + (c.sonar_rim_m + range_m) * u;
}

void PathFollower::follow(std::vector<Eigen::Vector2d> path) {
  path_ = std::move(path);
  next_ = path_.empty() ? 0 : 1;  // the first waypoint is where the robot stands
  turning_ = true;
}

FollowCommand PathFollower::command(const Pose2& belief, std::span<const double> sonar_m) {
  FollowCommand out;
  const Eigen::Vector2d here(belief.x_m, belief.y_m);
  // Waypoints already within their tolerance are passed.
  while (next_ < path_.size()) {
    const bool last = next_ + 1 == path_.size();
    const double tol = last ? config_.goal_tolerance_m : config_.waypoint_tolerance_m;
    if ((path_[next_] - here).norm() > tol) break;
    ++next_;
    turning_ = true;
  }
  if (arrived()) return out;  // kArrived, standing still

  const Eigen::Vector2d to = path_[next_] - here;
  const double distance = to.norm();
  const double error = wrap(std::atan2(to.y(), to.x()) - belief.yaw_rad);
  const double dt = std::max(config_.period_s, 1e-6);
  if (std::abs(error) > config_.turn_again_rad) turning_ = true;
  if (turning_ && std::abs(error) <= config_.align_rad) turning_ = false;
  if (turning_) {  // on the spot: no sonar stop (the robot sweeps only its own footprint)
    out.state = FollowState::kTurning;
    out.omega_rad_s = std::clamp(error / dt, -config_.max_turn_rad_s, config_.max_turn_rad_s);
    return out;
  }

  // The corridor ahead: echoes within the robot's width, from its front to stop_range_m beyond
  // it, and no farther than the waypoint (a wall behind the goal does not stop the robot).
  const Eigen::Vector2d u(std::cos(belief.yaw_rad), std::sin(belief.yaw_rad));
  const Eigen::Vector2d left(-u.y(), u.x());
  const double reach =
      std::min(config_.sonar_rim_m + config_.stop_range_m, distance + config_.sonar_rim_m);
  for (std::size_t i = 0; i < sonar_m.size(); ++i) {
    const double r = sonar_m[i];
    if (!std::isfinite(r) || r < 0.0) continue;
    const Eigen::Vector2d p = sonar_echo(belief, int(i), r, config_);
    const double ahead = (p - here).dot(u), across = (p - here).dot(left);
    if (ahead > 0.0 && ahead <= reach && std::abs(across) <= config_.half_width_m)
      out.obstacles.push_back(p);
  }
  if (!out.obstacles.empty()) {
    out.state = FollowState::kBlocked;
    return out;
  }

  out.state = FollowState::kDriving;
  const bool last = next_ + 1 == path_.size();
  double v = config_.max_speed_m_s;
  if (last) v = std::min({v, std::sqrt(2.0 * config_.decel_m_s2 * distance), distance / dt});
  // Off the line by the heading error, the robot would miss the waypoint: slow with its cosine.
  out.v_m_s = std::max(0.0, v * std::cos(error));
  out.omega_rad_s =
      std::clamp(config_.heading_gain * error, -config_.max_turn_rad_s, config_.max_turn_rad_s);
  return out;
}

}  // namespace yawscan::core::reconstruct
