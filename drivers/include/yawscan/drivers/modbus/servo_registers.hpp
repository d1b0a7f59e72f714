// The scanDrive servo amplifier's Modbus register map (docs/protocols.md "Modbus register map")
// as a pure codec: fixed register blocks <-> plain structs in deg/s and °C. No I/O.
#pragma once

#include <array>
#include <cstdint>

namespace yawscan::drivers::modbus {

// Holding registers (read FC 03, write FC 06 / FC 16), from address 0.
inline constexpr int kHoldingBase = 0;
inline constexpr int kRegControl = 0;   // control word, bits below
inline constexpr int kRegSetPoint = 1;  // speed set point, int16, 0.1 deg/s per LSB
inline constexpr std::size_t kHoldingCount = 2;

// Input registers (read FC 04), from address 0.
inline constexpr int kInputBase = 0;
inline constexpr int kRegStatus = 0;       // status word, bits below
inline constexpr int kRegFaultCode = 1;    // 0 = none, see FaultCode
inline constexpr int kRegTemperature = 2;  // power stage temperature, int16, 0.1 °C per LSB
inline constexpr int kRegActualSpeed = 3;  // measured speed, int16, 0.1 deg/s per LSB
inline constexpr std::size_t kInputCount = 4;

using HoldingBlock = std::array<std::uint16_t, kHoldingCount>;
using InputBlock = std::array<std::uint16_t, kInputCount>;

// Control word bits.
inline constexpr std::uint16_t kCtlEnable = 1u << 0;      // power stage on (level)
inline constexpr std::uint16_t kCtlFaultReset = 1u << 1;  // clear a latched fault (self-clearing)

// Status word bits.
inline constexpr std::uint16_t kStReady = 1u << 0;    // powered and no fault: may be enabled
inline constexpr std::uint16_t kStEnabled = 1u << 1;  // power stage on
inline constexpr std::uint16_t kStAtSpeed = 1u << 2;  // |actual - set point| within tolerance
inline constexpr std::uint16_t kStMoving = 1u << 3;   // |actual| > 0.5 deg/s
inline constexpr std::uint16_t kStFault = 1u << 4;    // a fault is latched (code in register 1)
inline constexpr std::uint16_t kStWarning = 1u << 5;  // temperature warning, still running
inline constexpr std::uint16_t kStLimited = 1u << 6;  // set point clipped to the drive's limit

// Fault codes (input register 1).
enum class FaultCode : std::uint16_t {
  kNone = 0,
  kOverTemperature = 1,
  kOverCurrent = 2,
  kFeedbackLoss = 3,
  kDcBusUnderVoltage = 4,
  kFollowingError = 5,
};
// "over temperature", ...; "unknown" for codes outside the list.
const char* fault_name(std::uint16_t code);

// The unit of both speed registers and the temperature register.
inline constexpr double kSpeedLsbDegS = 0.1;
inline constexpr double kTemperatureLsbC = 0.1;
// The largest speed the registers can carry (int16 at 0.1 deg/s).
inline constexpr double kMaxEncodableSpeedDegS = 3276.7;

// Signed fixed point: rounded to the nearest LSB, saturated at the int16 range; NaN is 0.
std::uint16_t encode_fixed(double value, double lsb);
double decode_fixed(std::uint16_t reg, double lsb);

struct ServoCommand {
  bool enable = false;
  bool fault_reset = false;
  double speed_deg_s = 0.0;
};

struct ServoStatus {
  std::uint16_t status_word = 0;
  std::uint16_t fault_code = 0;
  double temperature_c = 0.0;
  double actual_speed_deg_s = 0.0;

  bool ready() const { return (status_word & kStReady) != 0; }
  bool enabled() const { return (status_word & kStEnabled) != 0; }
  bool at_speed() const { return (status_word & kStAtSpeed) != 0; }
  bool moving() const { return (status_word & kStMoving) != 0; }
  bool fault() const { return (status_word & kStFault) != 0; }
  bool warning() const { return (status_word & kStWarning) != 0; }
  bool limited() const { return (status_word & kStLimited) != 0; }
};

HoldingBlock encode_command(const ServoCommand& c);
ServoCommand decode_command(const HoldingBlock& b);
InputBlock encode_status(const ServoStatus& s);
ServoStatus decode_status(const InputBlock& b);

}  // namespace yawscan::drivers::modbus
