// The hard-timed assembler thread's work: it consumes the device rings in time order per
// device — scanDrive samples and index edges into the DriveTracker (aligned drive angle, index
// check), wheel and gyro samples into dead reckoning (the base's pose). Scan assembly and move
// compensation build on it. step() never allocates, locks or blocks.
#pragma once

#include <array>
#include <atomic>
#include <memory>

#include <nlohmann/json.hpp>

#include "yawscan/config/sections.hpp"
#include "yawscan/core/dead_reckoning.hpp"
#include "yawscan/daemon/can_link.hpp"
#include "yawscan/daemon/drive_tracker.hpp"
#include "yawscan/daemon/gpio_link.hpp"

namespace yawscan::daemon {

class Assembler {
 public:
  // Either link may be null (disabled); the assembler then ignores that device.
  Assembler(const config::YawscanConfig& config, CanLink* can, GpioLink* gpio);

  void step(core::MonoTime now, RtLog& log);

  const DriveTracker& drive() const { return drive_; }
  nlohmann::json status(core::MonoTime now) const;  // any thread

 private:
  CanLink* can_;
  GpioLink* gpio_;
  DriveTracker drive_;
  core::DeadReckoning odometry_;
  std::atomic<double> x_m_{0.0}, y_m_{0.0}, yaw_rad_{0.0}, distance_m_{0.0}, bias_{0.0};
  std::atomic<std::int64_t> pose_time_ns_{0};
  std::atomic<std::uint64_t> wheel_samples_{0}, gyro_samples_{0}, incline_samples_{0},
      sonar_samples_{0};
  std::atomic<double> pitch_rad_{0.0}, roll_rad_{0.0};
  std::array<std::atomic<float>, 24> sonar_m_{};  // latest range per sonar; NaN: no echo
  std::atomic<std::size_t> sonars_{0};            // highest sonar index seen + 1
};

}  // namespace yawscan::daemon
