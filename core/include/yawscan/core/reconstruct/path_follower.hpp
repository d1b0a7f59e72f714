// The mobility module's driver (paper 000 §2, §6.2): follows a path of waypoints with velocity
// commands for the base (the CAN VelocityCommand's forward speed and yaw rate), from where the
// robot believes it is, one command per control period. Towards each waypoint it turns on the
// spot until it faces it, then drives with its heading corrected, slowing down into the goal;
// a waypoint is reached within its tolerance. The sonar ring looks ahead: an echo inside the
// corridor ahead (within `half_width_m` across, ahead of the centre up to the rim plus
// `stop_range_m`, not beyond the waypoint) stops the robot, and the echoes are handed back as
// obstacles so that the
// caller can wait for a person to pass and else plan round them (MotionGrid::with_obstacles).
// Pure: no I/O, clocks or threads; its verb `command`.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "yawscan/core/dead_reckoning.hpp"

namespace yawscan::core::reconstruct {

struct FollowerConfig {
  double period_s = 0.05;        // one command per this (the CAN heartbeat)
  double max_speed_m_s = 0.3;    // forward
  double max_turn_rad_s = 0.5;   // yaw rate
  double decel_m_s2 = 0.5;       // the speed into the goal: at most sqrt(2 a d)
  double align_rad = 0.01;       // turning on the spot ends this close to the waypoint's bearing
  double turn_again_rad = 0.35;  // driving, a larger heading error stops to turn on the spot
  double heading_gain = 2.0;     // driving: yaw rate = this x the heading error (1/s)
  double waypoint_tolerance_m = 0.1;  // an intermediate waypoint this close is passed
  double goal_tolerance_m = 0.02;     // the last one this close is reached
  // The sonar ring: `sonars` evenly spaced round the rim (this far from the centre), the first
  // ahead.
  int sonars = 8;
  double sonar_rim_m = 0.3;
  // The corridor the robot sweeps: its radius (the mobility grid's 0.3 m) less half a grid cell,
  // as close as the grid's paths pass a wall (a door's jamb beside the robot does not stop it).
  double half_width_m = 0.25;
  double stop_range_m = 0.5;  // an echo this far beyond the rim, or closer, in the corridor stops
};

enum class FollowState : std::uint8_t {
  kTurning,  // on the spot, towards the next waypoint
  kDriving,
  kBlocked,  // stopped: the sonar sees an obstacle ahead
  kArrived,  // the path's end reached (or no path)
};
const char* to_string(FollowState s);

struct FollowCommand {
  double v_m_s = 0.0;
  double omega_rad_s = 0.0;
  FollowState state = FollowState::kArrived;
  std::vector<Eigen::Vector2d> obstacles;  // kBlocked: the echoes in the corridor (world)
};

// Where sonar `i`'s echo at `range_m` lies (world), the robot at `pose`.
Eigen::Vector2d sonar_echo(const Pose2& pose, int i, double range_m, const FollowerConfig& c);

class PathFollower {
 public:
  explicit PathFollower(FollowerConfig config = {}) : config_(config) {}

  // A new path (MotionGrid::path: the first waypoint where the robot stands).
  void follow(std::vector<Eigen::Vector2d> path);
  // The command for the next period, the robot at `belief`, the sonar's latest ranges (m; one
  // per sonar, NaN: no echo; empty: no sonar).
  FollowCommand command(const Pose2& belief, std::span<const double> sonar_m);

  bool arrived() const { return next_ >= path_.size(); }
  const std::vector<Eigen::Vector2d>& path() const { return path_; }
  std::size_t next_waypoint() const { return next_; }
  const FollowerConfig& config() const { return config_; }

 private:
  FollowerConfig config_;
  std::vector<Eigen::Vector2d> path_;
  std::size_t next_ = 0;
  bool turning_ = true;
};

}  // namespace yawscan::core::reconstruct
