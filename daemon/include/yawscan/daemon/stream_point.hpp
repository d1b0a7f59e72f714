// One measured point as the assembler hands it to the stream (the TCP server, issue 7): its
// polar measurement (r, theta: the drive, phi: the beam), intensity, time and world position.
#pragma once

#include <cstdint>

namespace yawscan::daemon {

struct StreamPoint {
  std::int64_t time_ns = 0;  // CLOCK_MONOTONIC
  float range_m = 0, theta_rad = 0, phi_rad = 0, intensity = 0;
  float x = 0, y = 0, z = 0;  // world (odometry) frame, move-compensated
  std::uint32_t scan = 0;     // the cloud it went into (its index); UINT32_MAX: none
  std::uint16_t beam = 0;
};

}  // namespace yawscan::daemon
