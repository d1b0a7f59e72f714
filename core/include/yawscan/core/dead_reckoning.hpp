// 3D dead reckoning of a skid-steer base (paper 001 §II-A: wheel odometry and a gyroscope): heading
// from the integrated gyro (skid steering slips in turns, a fibre-optic gyro does not), distance
// from the mean of both wheels, at the mid-interval heading, along the slope the inclinometer
// reports (pitch > 0 nose down: driving forward descends by d sin(pitch)); the orientation is
// R = Rz(yaw) Ry(pitch) Rx(roll) with pitch and roll as last measured (docs/architecture.md
// "Dead reckoning"). The gyro's bias is learned while the wheels stand still; without gyro
// samples (or with invalid ones) the heading comes from the wheels.
// Pure: times come in as arguments; fixed state, no allocation.
#pragma once

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/time.hpp"

namespace yawscan::core {

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

struct DeadReckoningConfig {
  double track_m = 0.6;             // effective skid-steer track (wheel-only heading)
  double gyro_bias_rad_s = 0.0;     // initial bias estimate
  Nanos gyro_timeout{100'000'000};  // older gyro data: heading from the wheels
  Nanos still_for{1'000'000'000};   // wheels still this long: the gyro's rate is its bias
  double bias_gain = 0.02;          // how fast the still-standing bias estimate follows
  Pose2 initial;                    // where the base starts (the world frame's x, y, yaw)
  double initial_z_m = 0.0;
};

class DeadReckoning {
 public:
  explicit DeadReckoning(DeadReckoningConfig config = {});

  void add_gyro(MonoTime t, double yaw_rate_rad_s, bool valid = true);
  void add_wheels(MonoTime t, double left_m, double right_m);  // cumulative travel per side
  void add_incline(MonoTime t, double pitch_rad, double roll_rad, bool valid = true);

  const Pose2& pose() const { return pose_; }
  StampedPose pose3() const;  // the 3D pose at time()
  double z_m() const { return z_m_; }
  double pitch_rad() const { return pitch_; }
  double roll_rad() const { return roll_; }
  MonoTime time() const { return wheels_time_; }  // of pose()
  double gyro_bias() const { return bias_; }
  double distance_m() const { return distance_m_; }

 private:
  double yaw_at(MonoTime t) const;  // gyro-integrated heading, extrapolated to t

  DeadReckoningConfig config_;
  Pose2 pose_;
  double z_m_ = 0.0;
  double pitch_ = 0.0, roll_ = 0.0;
  double distance_m_ = 0.0;
  // Gyro integration.
  bool gyro_started_ = false;
  MonoTime gyro_time_{};
  double gyro_rate_ = 0.0;  // bias removed
  double gyro_yaw_ = 0.0;   // at gyro_time_
  double bias_ = 0.0;
  // Wheels.
  bool wheels_started_ = false;
  MonoTime wheels_time_{};
  double left_m_ = 0.0, right_m_ = 0.0;
  MonoTime still_since_{};
};

}  // namespace yawscan::core
