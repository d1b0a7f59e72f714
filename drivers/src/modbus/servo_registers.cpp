// The servo amplifier's register codec (see header).
#include "yawscan/drivers/modbus/servo_registers.hpp"

#include <cmath>

namespace yawscan::drivers::modbus {

const char* fault_name(std::uint16_t code) {
  switch (static_cast<FaultCode>(code)) {
    case FaultCode::kNone:
      return "none";
    case FaultCode::kOverTemperature:
      return "over temperature";
    case FaultCode::kOverCurrent:
      return "over current";
    case FaultCode::kFeedbackLoss:
      return "feedback loss";
    case FaultCode::kDcBusUnderVoltage:
      return "DC bus under voltage";
    case FaultCode::kFollowingError:
      return "following error";
  }
  return "unknown";
}

std::uint16_t encode_fixed(double value, double lsb) {
  if (std::isnan(value)) return 0;
  const double counts = std::round(value / lsb);
  const double clamped = std::fmax(-32768.0, std::fmin(32767.0, counts));
  const auto s = static_cast<std::int16_t>(clamped);
  return static_cast<std::uint16_t>(s);
}

double decode_fixed(std::uint16_t reg, double lsb) {
  return static_cast<double>(static_cast<std::int16_t>(reg)) * lsb;
}

HoldingBlock encode_command(const ServoCommand& c) {
  HoldingBlock b{};
  b[kRegControl] = static_cast<std::uint16_t>((c.enable ? kCtlEnable : 0u) |
                                              (c.fault_reset ? kCtlFaultReset : 0u));
  b[kRegSetPoint] = encode_fixed(c.speed_deg_s, kSpeedLsbDegS);
  return b;
}

ServoCommand decode_command(const HoldingBlock& b) {
  ServoCommand c;
  c.enable = (b[kRegControl] & kCtlEnable) != 0;
  c.fault_reset = (b[kRegControl] & kCtlFaultReset) != 0;
  c.speed_deg_s = decode_fixed(b[kRegSetPoint], kSpeedLsbDegS);
  return c;
}

InputBlock encode_status(const ServoStatus& s) {
  InputBlock b{};
  b[kRegStatus] = s.status_word;
  b[kRegFaultCode] = s.fault_code;
  b[kRegTemperature] = encode_fixed(s.temperature_c, kTemperatureLsbC);
  b[kRegActualSpeed] = encode_fixed(s.actual_speed_deg_s, kSpeedLsbDegS);
  return b;
}

ServoStatus decode_status(const InputBlock& b) {
  ServoStatus s;
  s.status_word = b[kRegStatus];
  s.fault_code = b[kRegFaultCode];
  s.temperature_c = decode_fixed(b[kRegTemperature], kTemperatureLsbC);
  s.actual_speed_deg_s = decode_fixed(b[kRegActualSpeed], kSpeedLsbDegS);
  return s;
}

}  // namespace yawscan::drivers::modbus
