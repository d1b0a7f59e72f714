// DeadReckoning (see header).
#include "yawscan/core/dead_reckoning.hpp"

#include <cmath>

namespace yawscan::core {

DeadReckoning::DeadReckoning(DeadReckoningConfig config)
    : config_(config),
      pose_(config.initial),
      z_m_(config.initial_z_m),
      bias_(config.gyro_bias_rad_s) {}

void DeadReckoning::add_incline(MonoTime, double pitch_rad, double roll_rad, bool valid) {
  if (!valid) return;
  pitch_ = pitch_rad;
  roll_ = roll_rad;
}

StampedPose DeadReckoning::pose3() const {
  StampedPose p;
  p.time = wheels_time_;
  p.rotation = Eigen::AngleAxisd(pose_.yaw_rad, Eigen::Vector3d::UnitZ()) *
               Eigen::AngleAxisd(pitch_, Eigen::Vector3d::UnitY()) *
               Eigen::AngleAxisd(roll_, Eigen::Vector3d::UnitX());
  p.translation = {pose_.x_m, pose_.y_m, z_m_};
  return p;
}

double DeadReckoning::yaw_at(MonoTime t) const {
  return gyro_yaw_ + gyro_rate_ * to_seconds(t - gyro_time_);
}

void DeadReckoning::add_gyro(MonoTime t, double yaw_rate_rad_s, bool valid) {
  if (!valid) return;
  if (!gyro_started_) {
    gyro_started_ = true;
    gyro_yaw_ = pose_.yaw_rad;
  } else if (t > gyro_time_) {
    // Trapezoid between the last sample and this one.
    const double rate = yaw_rate_rad_s - bias_;
    gyro_yaw_ += 0.5 * (gyro_rate_ + rate) * to_seconds(t - gyro_time_);
  } else {
    return;  // out of order: ignored
  }
  const bool still = wheels_started_ && still_since_ != MonoTime{} &&
                     wheels_time_ - still_since_ >= config_.still_for;
  if (still) bias_ += config_.bias_gain * (yaw_rate_rad_s - bias_);
  gyro_rate_ = still ? 0.0 : yaw_rate_rad_s - bias_;
  gyro_time_ = t;
}

void DeadReckoning::add_wheels(MonoTime t, double left_m, double right_m) {
  if (!wheels_started_ || t <= wheels_time_) {
    if (!wheels_started_) {
      wheels_started_ = true;
      wheels_time_ = t;
      left_m_ = left_m;
      right_m_ = right_m;
      still_since_ = t;
    }
    return;
  }
  const double dl = left_m - left_m_, dr = right_m - right_m_;
  const double d = 0.5 * (dl + dr);
  const bool gyro_fresh = gyro_started_ && t - gyro_time_ < config_.gyro_timeout;
  double yaw0 = pose_.yaw_rad, yaw1 = 0.0;
  if (gyro_fresh) {
    yaw1 = yaw_at(t);
  } else {
    yaw1 = yaw0 + (dr - dl) / config_.track_m;
    gyro_yaw_ = yaw1;  // the gyro picks up from here when it returns
    gyro_time_ = t;
    gyro_rate_ = 0.0;
  }
  const double mid = 0.5 * (yaw0 + yaw1);
  const double level = d * std::cos(pitch_);
  pose_.x_m += level * std::cos(mid);
  pose_.y_m += level * std::sin(mid);
  z_m_ -= d * std::sin(pitch_);
  pose_.yaw_rad = yaw1;
  distance_m_ += std::abs(d);
  if (dl != 0.0 || dr != 0.0) still_since_ = t;
  wheels_time_ = t;
  left_m_ = left_m;
  right_m_ = right_m;
}

}  // namespace yawscan::core
