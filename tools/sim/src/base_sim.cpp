// BaseSim (see header).
#include "yawscan/sim/base_sim.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "yawscan/drivers/can/base_frames.hpp"
#include "yawscan/sim/sim_clock.hpp"

namespace yawscan::sim {

namespace can = drivers::can;

namespace {

double approach(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}

// Distance from (x, y) along `angle` to the inside of the box |x| <= hx, |y| <= hy.
double range_to_box(double x, double y, double angle, double hx, double hy) {
  const double dx = std::cos(angle), dy = std::sin(angle);
  double t = 1e9;
  if (dx > 1e-9) t = std::min(t, (hx - x) / dx);
  if (dx < -1e-9) t = std::min(t, (-hx - x) / dx);
  if (dy > 1e-9) t = std::min(t, (hy - y) / dy);
  if (dy < -1e-9) t = std::min(t, (-hy - y) / dy);
  return std::max(t, 0.0);
}

}  // namespace

BaseSim::BaseSim(BaseSimConfig config, CanHub& hub)
    : config_(config), hub_(hub), rng_(config.seed) {
  hub_.add_listener([this](const can::CanRx& rx) { on_frame(rx); });
}

BaseSim::~BaseSim() { stop(); }

void BaseSim::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void BaseSim::stop() {
  if (running_.exchange(false) && thread_.joinable()) thread_.join();
}

void BaseSim::on_frame(const can::CanRx& rx) {
  const std::uint32_t id = can::frame_id(rx.frame);
  std::lock_guard lock(mutex_);
  if (id == config_.command_id) {
    if (auto c = can::decode_velocity(rx.frame)) {
      ++counters_.commands;
      cmd_v_ = c->v_mm_s / 1000.0;
      cmd_omega_ = c->omega_mrad_s / 1000.0;
      cmd_drive_ = (c->flags & can::VelocityCommand::kDrive) != 0;
      last_command_ = rx.time;
      counters_.timed_out = false;
    }
  } else if (id == config_.estop_id) {
    if (auto e = can::decode_estop(rx.frame)) {
      if (e->engage && !counters_.estop_latched) ++counters_.estops;
      counters_.estop_latched = e->engage;
    }
  }
}

void BaseSim::run() {
  const core::Nanos period = std::chrono::milliseconds(1);
  core::MonoTime last = sim_now();
  core::MonoTime next = last + period;
  while (running_.load(std::memory_order_acquire)) {
    sleep_until(next);
    const core::MonoTime now = sim_now();
    step(now, core::to_seconds(now - last));
    publish(now);
    last = now;
    next += period;
    if (next < now) next = now + period;
  }
}

void BaseSim::step(core::MonoTime now, double dt) {
  std::lock_guard lock(mutex_);
  const bool fresh =
      !counters_.timed_out && core::to_seconds(now - last_command_) <= config_.command_timeout_s;
  if (!fresh && !counters_.timed_out) {
    counters_.timed_out = true;
    ++counters_.command_timeouts;
  }
  const bool drive = fresh && cmd_drive_ && !counters_.estop_latched;
  const double v_target = drive ? cmd_v_ : 0.0;
  const double w_target = drive ? cmd_omega_ : 0.0;
  pose_.v_m_s = approach(pose_.v_m_s, v_target, config_.max_accel_m_s2 * dt);
  pose_.omega_rad_s = approach(pose_.omega_rad_s, w_target, config_.max_yaw_accel_rad_s2 * dt);
  // Skid steer: each side's speed from (v, omega); the pose integrates at the mid-step heading.
  const double half = config_.track_m / 2.0;
  pose_.left_m += (pose_.v_m_s - pose_.omega_rad_s * half) * dt;
  pose_.right_m += (pose_.v_m_s + pose_.omega_rad_s * half) * dt;
  const double mid = pose_.yaw_rad + 0.5 * pose_.omega_rad_s * dt;
  pose_.x_m += pose_.v_m_s * std::cos(mid) * dt;
  pose_.y_m += pose_.v_m_s * std::sin(mid) * dt;
  pose_.yaw_rad += pose_.omega_rad_s * dt;
  elapsed_ += dt;
}

void BaseSim::publish(core::MonoTime /*now*/) {
  std::vector<can_frame> out;
  {
    std::lock_guard lock(mutex_);
    std::normal_distribution<double> unit(0.0, 1.0);
    if (elapsed_ >= wheels_due_) {
      wheels_due_ += 1.0 / config_.wheels_hz;
      can::WheelsFrame w;
      w.left = static_cast<std::uint32_t>(static_cast<std::int64_t>(
                   std::llround(pose_.left_m * config_.ticks_per_metre))) &
               0xFFFFFF;
      w.right = static_cast<std::uint32_t>(static_cast<std::int64_t>(
                    std::llround(pose_.right_m * config_.ticks_per_metre))) &
                0xFFFFFF;
      w.seq = wheels_seq_++;
      w.flags = static_cast<std::uint8_t>(
          (counters_.estop_latched ? can::WheelsFrame::kEstop : 0) |
          (counters_.timed_out ? can::WheelsFrame::kCommandTimeout : can::WheelsFrame::kMotorsOn));
      out.push_back(can::encode(w, config_.wheels_id));
    }
    if (elapsed_ >= gyro_due_) {
      gyro_due_ += 1.0 / config_.gyro_hz;
      const double rate =
          pose_.omega_rad_s + config_.gyro_bias_rad_s + config_.gyro_noise_rad_s * unit(rng_);
      out.push_back(can::encode(can::GyroFrame{static_cast<std::int32_t>(std::lround(rate * 1e6)),
                                               gyro_seq_++, can::GyroFrame::kValid},
                                config_.gyro_id));
    }
    if (elapsed_ >= incline_due_) {
      incline_due_ += 1.0 / config_.incline_hz;
      const auto tilt = [&] {
        return static_cast<std::int16_t>(std::lround(config_.incline_noise_rad * unit(rng_) * 1e4));
      };
      out.push_back(
          can::encode(can::InclineFrame{tilt(), tilt(), incline_seq_++, can::InclineFrame::kValid},
                      config_.incline_id));
    }
    if (elapsed_ >= sonar_due_) {
      sonar_due_ += 1.0 / config_.sonar_hz;
      for (int first = 0; first < config_.sonars;
           first += static_cast<int>(can::SonarFrame::kPerFrame)) {
        can::SonarFrame s;
        s.first = static_cast<std::uint8_t>(first);
        for (std::size_t k = 0; k < can::SonarFrame::kPerFrame; ++k) {
          const int i = first + static_cast<int>(k);
          if (i >= config_.sonars) {
            s.ranges_mm[k] = can::SonarFrame::kNoEcho;
            continue;
          }
          const double a = pose_.yaw_rad + 2.0 * std::numbers::pi * i / config_.sonars;
          const double r =
              range_to_box(pose_.x_m, pose_.y_m, a, config_.room_half_x_m, config_.room_half_y_m);
          s.ranges_mm[k] = r > 10.0 ? can::SonarFrame::kNoEcho
                                    : static_cast<std::uint16_t>(std::lround(r * 1000.0));
        }
        s.seq = sonar_seq_++;
        out.push_back(can::encode(s, config_.sonar_id));
      }
    }
    counters_.frames += out.size();
  }
  for (const can_frame& f : out) hub_.send(f);
}

BasePose BaseSim::pose() const {
  std::lock_guard lock(mutex_);
  return pose_;
}

BaseSim::Counters BaseSim::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

}  // namespace yawscan::sim
