// The simulated scanDrive servo amplifier's behaviour, without a transport: enable, set point,
// a first-order response of the actual speed, the drive angle (its exact integral), a power-stage
// temperature that follows the speed slowly, and latched fault codes. Pure: time comes in as
// MonoTime arguments (update(now)); ModbusServoServer puts it on Modbus.
#pragma once

#include <cstdint>

#include "yawscan/core/time.hpp"
#include "yawscan/drivers/modbus/servo_registers.hpp"

namespace yawscan::sim {

struct ServoAmplifierConfig {
  double time_constant_s = 0.3;       // speed follows the set point as 1 - exp(-t / tau)
  double max_speed_deg_s = 720.0;     // set points beyond are clipped (status bit "limited")
  double ambient_c = 25.0;            // temperature at rest
  double heating_c_per_deg_s = 0.05;  // steady-state rise above ambient per deg/s of |speed|
  double thermal_time_constant_s = 120.0;
  double warning_c = 70.0;  // status bit "warning" from here
  double trip_c = 85.0;     // over-temperature fault from here (reset below warning_c)
  double at_speed_tolerance_deg_s = 1.0;  // or 2 % of the set point, whichever is larger
  double moving_threshold_deg_s = 0.5;
};

class ServoAmplifier {
 public:
  explicit ServoAmplifier(ServoAmplifierConfig config = {});

  // Advances the model to `now`. The first call only sets the clock; a time earlier than the
  // last one changes nothing (callers on different threads may race by a few microseconds).
  void update(core::MonoTime now);

  // The holding registers as a host writes them (FC 06 / FC 16): the control word's enable bit
  // is a level (ignored while a fault is latched), its fault-reset bit clears the fault when the
  // cause is gone and reads back as 0.
  void write_control(std::uint16_t word);
  void write_set_point(double deg_s);  // clipped to +-max_speed_deg_s
  drivers::modbus::HoldingBlock holding() const;

  // The input registers (FC 04) at the last update().
  drivers::modbus::ServoStatus status() const;

  // Latches a fault (the power stage turns off; the speed decays to 0). Cleared by a reset.
  void inject_fault(drivers::modbus::FaultCode code);

  bool enabled() const { return enabled_; }
  std::uint16_t fault_code() const { return fault_; }
  double set_point_deg_s() const { return set_point_deg_s_; }
  double actual_speed_deg_s() const { return speed_deg_s_; }
  double angle_deg() const { return angle_deg_; }  // unwrapped, from 0 at the first update
  double temperature_c() const { return temperature_c_; }
  const ServoAmplifierConfig& config() const { return config_; }

 private:
  double target() const { return enabled_ ? set_point_deg_s_ : 0.0; }
  void step(double dt_s);

  ServoAmplifierConfig config_;
  bool started_ = false;
  core::MonoTime last_{};
  std::uint16_t control_ = 0;
  bool enabled_ = false;
  bool limited_ = false;
  std::uint16_t fault_ = 0;
  double set_point_deg_s_ = 0.0;  // after clipping
  double speed_deg_s_ = 0.0;
  double angle_deg_ = 0.0;
  double temperature_c_;
};

}  // namespace yawscan::sim
