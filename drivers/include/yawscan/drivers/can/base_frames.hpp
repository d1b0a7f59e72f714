// The robot base's CAN frames (docs/protocols.md "CAN"): odometry from the base (wheel counts,
// gyro yaw rate, inclinometer, sonar) and commands to it (velocity with heartbeat, emergency
// stop). Pure codecs in protocol units; the daemon converts to SI with its configuration.
#pragma once

#include <array>
#include <optional>

#include "yawscan/drivers/can/can_types.hpp"

namespace yawscan::drivers::can {

struct WheelsFrame {
  std::uint32_t left = 0;  // 24-bit wrapping wheel counts, forward positive
  std::uint32_t right = 0;
  std::uint8_t seq = 0;
  std::uint8_t flags = 0;  // k* bits
  static constexpr std::uint8_t kMotorsOn = 0x01;
  static constexpr std::uint8_t kEstop = 0x02;           // emergency stop latched
  static constexpr std::uint8_t kCommandTimeout = 0x04;  // stopped: commands stopped coming
  friend bool operator==(const WheelsFrame&, const WheelsFrame&) = default;
};

struct GyroFrame {
  std::int32_t yaw_rate_urad_s = 0;  // counter-clockwise positive, µrad/s
  std::uint8_t seq = 0;
  std::uint8_t status = 0;  // kValid
  static constexpr std::uint8_t kValid = 0x01;
  friend bool operator==(const GyroFrame&, const GyroFrame&) = default;
};

struct InclineFrame {
  std::int16_t pitch_1e4_rad = 0;  // 0.1 mrad
  std::int16_t roll_1e4_rad = 0;
  std::uint8_t seq = 0;
  std::uint8_t status = 0;  // kValid
  static constexpr std::uint8_t kValid = 0x01;
  friend bool operator==(const InclineFrame&, const InclineFrame&) = default;
};

struct SonarFrame {
  static constexpr std::size_t kPerFrame = 3;
  static constexpr std::uint16_t kNoEcho = 0xFFFF;
  std::uint8_t first = 0;  // index of ranges_mm[0] in the sonar ring
  std::array<std::uint16_t, kPerFrame> ranges_mm{};
  std::uint8_t seq = 0;
  friend bool operator==(const SonarFrame&, const SonarFrame&) = default;
};

struct VelocityCommand {
  std::int16_t v_mm_s = 0;        // forward speed
  std::int16_t omega_mrad_s = 0;  // yaw rate, counter-clockwise positive
  std::uint8_t seq = 0;
  std::uint8_t flags = 0;  // kDrive: 0 brakes
  static constexpr std::uint8_t kDrive = 0x01;
  friend bool operator==(const VelocityCommand&, const VelocityCommand&) = default;
};

struct EstopCommand {
  bool engage = true;  // false releases a latched stop
  std::uint8_t seq = 0;
  static constexpr std::uint8_t kEngage = 0xE5;
  static constexpr std::uint8_t kRelease = 0x5E;
  friend bool operator==(const EstopCommand&, const EstopCommand&) = default;
};

can_frame encode(const WheelsFrame& f, std::uint32_t id);
can_frame encode(const GyroFrame& f, std::uint32_t id);
can_frame encode(const InclineFrame& f, std::uint32_t id);
can_frame encode(const SonarFrame& f, std::uint32_t id);
can_frame encode(const VelocityCommand& f, std::uint32_t id);
can_frame encode(const EstopCommand& f, std::uint32_t id);

std::optional<WheelsFrame> decode_wheels(const can_frame& frame);
std::optional<GyroFrame> decode_gyro(const can_frame& frame);
std::optional<InclineFrame> decode_incline(const can_frame& frame);
std::optional<SonarFrame> decode_sonar(const can_frame& frame);
std::optional<VelocityCommand> decode_velocity(const can_frame& frame);
std::optional<EstopCommand> decode_estop(const can_frame& frame);

}  // namespace yawscan::drivers::can
