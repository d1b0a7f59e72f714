// Assembler (see header).
#include "yawscan/daemon/assembler.hpp"

#include <cmath>
#include <numbers>

namespace yawscan::daemon {

namespace {

core::DeadReckoningConfig odometry_config(const config::BaseConfig& base) {
  core::DeadReckoningConfig c;
  c.track_m = base.track_m;
  return c;
}

}  // namespace

Assembler::Assembler(const config::YawscanConfig& config, CanLink* can, GpioLink* gpio)
    : can_(can), gpio_(gpio), drive_(config.scan_drive), odometry_(odometry_config(config.base)) {}

void Assembler::step(core::MonoTime now, RtLog& log) {
  drive_.step(now, can_ ? &can_->drive_ring() : nullptr, gpio_ ? &gpio_->ring() : nullptr, log);
  if (can_ == nullptr) return;
  // Gyro first, up to the newest wheel sample's time, then the wheels: heading is interpolated
  // from gyro data that brackets each wheel sample as far as it has arrived.
  GyroSample g;
  while (can_->gyro_ring().try_pop(g)) {
    odometry_.add_gyro(g.received, g.yaw_rate_rad_s, g.valid);
    gyro_samples_.fetch_add(1, std::memory_order_relaxed);
  }
  WheelSample w;
  bool moved = false;
  while (can_->wheel_ring().try_pop(w)) {
    odometry_.add_wheels(w.received, w.left_m, w.right_m);
    wheel_samples_.fetch_add(1, std::memory_order_relaxed);
    moved = true;
  }
  if (moved) {
    const core::Pose2& p = odometry_.pose();
    x_m_.store(p.x_m, std::memory_order_relaxed);
    y_m_.store(p.y_m, std::memory_order_relaxed);
    yaw_rad_.store(p.yaw_rad, std::memory_order_relaxed);
    distance_m_.store(odometry_.distance_m(), std::memory_order_relaxed);
    bias_.store(odometry_.gyro_bias(), std::memory_order_relaxed);
    pose_time_ns_.store(core::to_ns(odometry_.time()), std::memory_order_relaxed);
  }
  InclineSample i;
  while (can_->incline_ring().try_pop(i)) {
    incline_samples_.fetch_add(1, std::memory_order_relaxed);
    if (!i.valid) continue;
    pitch_rad_.store(i.pitch_rad, std::memory_order_relaxed);
    roll_rad_.store(i.roll_rad, std::memory_order_relaxed);
  }
  SonarSample s;
  while (can_->sonar_ring().try_pop(s)) {
    sonar_samples_.fetch_add(1, std::memory_order_relaxed);
    for (std::size_t k = 0; k < s.range_m.size(); ++k) {
      const std::size_t index = s.first + k;
      if (index >= sonar_m_.size()) break;
      sonar_m_[index].store(s.range_m[k], std::memory_order_relaxed);
      if (index + 1 > sonars_.load(std::memory_order_relaxed) && !std::isnan(s.range_m[k])) {
        sonars_.store(index + 1, std::memory_order_relaxed);
      }
    }
  }
}

nlohmann::json Assembler::status(core::MonoTime now) const {
  const std::int64_t t = pose_time_ns_.load();
  nlohmann::json sonar = nlohmann::json::array();
  for (std::size_t k = 0; k < sonars_.load(); ++k) {
    const float r = sonar_m_[k].load();
    sonar.push_back(std::isnan(r) ? nlohmann::json(nullptr) : nlohmann::json(r));
  }
  return {
      {"drive", drive_.status(now)},
      {"odometry",
       {{"x_m", x_m_.load()},
        {"y_m", y_m_.load()},
        {"yaw_deg", yaw_rad_.load() * 180.0 / std::numbers::pi},
        {"distance_m", distance_m_.load()},
        {"gyro_bias_deg_s", bias_.load() * 180.0 / std::numbers::pi},
        {"pitch_deg", pitch_rad_.load() * 180.0 / std::numbers::pi},
        {"roll_deg", roll_rad_.load() * 180.0 / std::numbers::pi},
        {"wheel_samples", wheel_samples_.load()},
        {"gyro_samples", gyro_samples_.load()},
        {"incline_samples", incline_samples_.load()},
        {"sonar_samples", sonar_samples_.load()},
        {"sonar_m", sonar},
        {"age_s", t == 0 ? nlohmann::json(nullptr)
                         : nlohmann::json(core::to_seconds(now - core::mono_from_ns(t)))}}},
  };
}

}  // namespace yawscan::daemon
