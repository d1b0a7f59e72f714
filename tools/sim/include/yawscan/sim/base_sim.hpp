// The simulated robot base (ATRV-like skid steer) on the CAN hub: follows velocity commands with
// limited acceleration, stops when commands stop for command_timeout (the heartbeat) or on an
// emergency stop (latched until released), integrates its true pose, and publishes wheel counts,
// gyro yaw rate (with bias and noise), inclinometer and sonar at their rates.
#pragma once

#include <atomic>
#include <mutex>
#include <random>
#include <thread>

#include "yawscan/core/time.hpp"
#include "yawscan/sim/can_hub.hpp"

namespace yawscan::sim {

struct BaseSimConfig {
  std::uint32_t wheels_id = 0x201, gyro_id = 0x202, incline_id = 0x203, sonar_id = 0x204;
  std::uint32_t command_id = 0x101, estop_id = 0x080;
  double wheels_hz = 100.0, gyro_hz = 200.0, incline_hz = 20.0, sonar_hz = 10.0;
  double ticks_per_metre = 10000.0;
  double track_m = 0.6;
  double command_timeout_s = 0.25;
  double max_accel_m_s2 = 1.0;
  double max_yaw_accel_rad_s2 = 3.0;
  double gyro_bias_rad_s = 0.002;
  double gyro_noise_rad_s = 0.001;
  double incline_noise_rad = 0.0005;
  double room_half_x_m = 5.0;  // sonar sees a rectangular room centred on the start
  double room_half_y_m = 4.0;
  int sonars = 8;  // evenly spaced around the base, the first straight ahead
  std::uint32_t seed = 2;
};

struct BasePose {
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
  double v_m_s = 0.0, omega_rad_s = 0.0;
  double left_m = 0.0, right_m = 0.0;  // distance each side travelled
};

class BaseSim {
 public:
  struct Counters {
    std::uint64_t commands = 0;
    std::uint64_t command_timeouts = 0;
    std::uint64_t estops = 0;
    std::uint64_t frames = 0;
    bool estop_latched = false;
    bool timed_out = true;  // no command yet
  };

  BaseSim(BaseSimConfig config, CanHub& hub);  // listens on the hub: construct before hub.start()
  ~BaseSim();
  void start();
  void stop();
  BasePose pose() const;
  Counters counters() const;

 private:
  void on_frame(const drivers::can::CanRx& rx);
  void run();
  void step(core::MonoTime now, double dt);
  void publish(core::MonoTime now);

  BaseSimConfig config_;
  CanHub& hub_;
  mutable std::mutex mutex_;  // pose_, commands and counters vs. the hub thread and accessors
  BasePose pose_;
  double cmd_v_ = 0.0, cmd_omega_ = 0.0;
  bool cmd_drive_ = false;
  core::MonoTime last_command_{};
  Counters counters_;
  std::mt19937 rng_;
  std::uint8_t wheels_seq_ = 0, gyro_seq_ = 0, incline_seq_ = 0, sonar_seq_ = 0;
  double wheels_due_ = 0, gyro_due_ = 0, incline_due_ = 0, sonar_due_ = 0;  // seconds
  double elapsed_ = 0;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace yawscan::sim
