// What the can_rx thread hands on, in SI units with host (CLOCK_MONOTONIC) reception times: one
// plain struct per kind of CAN sample, each through its own SPSC ring.
#pragma once

#include <array>
#include <cstdint>

#include "yawscan/core/time.hpp"

namespace yawscan::daemon {

struct DriveSample {
  core::MonoTime received{};
  std::uint32_t drive_us = 0;  // the drive's own clock (aligned by the consumer)
  double angle_rad = 0.0;      // encoder count with the zero offset applied, in [0, 2 pi)
  std::uint8_t status = 0;     // drivers::can::EncoderFrame bits
  std::uint32_t lost_before = 0;
};

struct WheelSample {
  core::MonoTime received{};
  double left_m = 0.0;  // unwrapped travel of each side since the link started
  double right_m = 0.0;
  std::uint8_t flags = 0;  // drivers::can::WheelsFrame bits
  std::uint32_t lost_before = 0;
};

struct GyroSample {
  core::MonoTime received{};
  double yaw_rate_rad_s = 0.0;
  bool valid = false;
  std::uint32_t lost_before = 0;
};

struct InclineSample {
  core::MonoTime received{};
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
  bool valid = false;
};

struct SonarSample {
  core::MonoTime received{};
  std::uint8_t first = 0;
  std::array<float, 3> range_m{};  // NaN: no echo
};

}  // namespace yawscan::daemon
