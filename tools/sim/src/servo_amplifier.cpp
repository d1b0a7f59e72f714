// ServoAmplifier (see header).
#include "yawscan/sim/servo_amplifier.hpp"

#include <algorithm>
#include <cmath>

namespace yawscan::sim {

namespace mb = drivers::modbus;

ServoAmplifier::ServoAmplifier(ServoAmplifierConfig config)
    : config_(config), temperature_c_(config.ambient_c) {}

void ServoAmplifier::update(core::MonoTime now) {
  if (!started_) {
    started_ = true;
    last_ = now;
    return;
  }
  if (now <= last_) return;
  double dt = core::to_seconds(now - last_);
  last_ = now;
  // The speed and angle are exact for any step; the temperature is integrated in steps short
  // against its time constant.
  constexpr double kMaxStep = 0.1;
  while (dt > 0) {
    const double h = std::min(dt, kMaxStep);
    step(h);
    dt -= h;
  }
}

void ServoAmplifier::step(double dt_s) {
  const double u = target();
  const double tau = std::max(config_.time_constant_s, 1e-6);
  const double decay = std::exp(-dt_s / tau);
  const double v0 = speed_deg_s_;
  speed_deg_s_ = u + (v0 - u) * decay;
  angle_deg_ += u * dt_s + (v0 - u) * tau * (1.0 - decay);

  const double steady = config_.ambient_c + config_.heating_c_per_deg_s * std::fabs(speed_deg_s_);
  const double th = std::max(config_.thermal_time_constant_s, 1e-6);
  temperature_c_ = steady + (temperature_c_ - steady) * std::exp(-dt_s / th);
  if (fault_ == 0 && temperature_c_ >= config_.trip_c) {
    inject_fault(mb::FaultCode::kOverTemperature);
  }
}

void ServoAmplifier::write_control(std::uint16_t word) {
  if ((word & mb::kCtlFaultReset) != 0 && fault_ != 0) {
    const bool cause_gone = fault_ != static_cast<std::uint16_t>(mb::FaultCode::kOverTemperature) ||
                            temperature_c_ < config_.warning_c;
    if (cause_gone) fault_ = 0;
  }
  control_ = static_cast<std::uint16_t>(word & ~mb::kCtlFaultReset);
  enabled_ = (word & mb::kCtlEnable) != 0 && fault_ == 0;
}

void ServoAmplifier::write_set_point(double deg_s) {
  const double m = config_.max_speed_deg_s;
  limited_ = std::fabs(deg_s) > m;
  set_point_deg_s_ = std::clamp(deg_s, -m, m);
}

mb::HoldingBlock ServoAmplifier::holding() const {
  mb::HoldingBlock b{};
  b[mb::kRegControl] = control_;
  b[mb::kRegSetPoint] = mb::encode_fixed(set_point_deg_s_, mb::kSpeedLsbDegS);
  return b;
}

mb::ServoStatus ServoAmplifier::status() const {
  mb::ServoStatus s;
  std::uint16_t w = 0;
  if (fault_ == 0) w |= mb::kStReady;
  if (enabled_) w |= mb::kStEnabled;
  const double u = target();
  const double tolerance = std::max(config_.at_speed_tolerance_deg_s, 0.02 * std::fabs(u));
  if (enabled_ && std::fabs(speed_deg_s_ - u) <= tolerance) w |= mb::kStAtSpeed;
  if (std::fabs(speed_deg_s_) > config_.moving_threshold_deg_s) w |= mb::kStMoving;
  if (fault_ != 0) w |= mb::kStFault;
  if (temperature_c_ >= config_.warning_c) w |= mb::kStWarning;
  if (limited_) w |= mb::kStLimited;
  s.status_word = w;
  s.fault_code = fault_;
  s.temperature_c = temperature_c_;
  s.actual_speed_deg_s = speed_deg_s_;
  return s;
}

void ServoAmplifier::inject_fault(mb::FaultCode code) {
  if (code == mb::FaultCode::kNone) return;
  fault_ = static_cast<std::uint16_t>(code);
  enabled_ = false;
}

}  // namespace yawscan::sim
