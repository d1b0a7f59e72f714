// The simulated servo amplifier as a pure model: first-order response, exact angle, limits,
// temperature and latched faults, all on times passed in.
#include "yawscan/sim/servo_amplifier.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace yawscan::sim {
namespace {

namespace mb = drivers::modbus;

core::MonoTime at(double s) { return core::mono_from_ns(static_cast<std::int64_t>(s * 1e9)); }

ServoAmplifier enabled_at(double deg_s, ServoAmplifierConfig c = {}) {
  ServoAmplifier a(c);
  a.update(at(0));
  a.write_set_point(deg_s);
  a.write_control(mb::kCtlEnable);
  return a;
}

TEST(ServoAmplifier, SpeedFollowsTheSetPointWithAFirstOrderResponse) {
  ServoAmplifier a = enabled_at(100.0);
  a.update(at(0.3));  // one time constant
  EXPECT_NEAR(a.actual_speed_deg_s(), 100.0 * (1 - std::exp(-1.0)), 1e-9);
  a.update(at(3.0));
  EXPECT_NEAR(a.actual_speed_deg_s(), 100.0 * (1 - std::exp(-10.0)), 1e-9);
  EXPECT_TRUE(a.status().at_speed());
  EXPECT_TRUE(a.status().moving());
}

TEST(ServoAmplifier, StepSizeDoesNotChangeTheResult) {
  ServoAmplifier coarse = enabled_at(90.0);
  ServoAmplifier fine = enabled_at(90.0);
  coarse.update(at(1.0));
  for (int i = 1; i <= 1000; ++i) fine.update(at(i * 0.001));
  EXPECT_NEAR(coarse.actual_speed_deg_s(), fine.actual_speed_deg_s(), 1e-9);
  EXPECT_NEAR(coarse.angle_deg(), fine.angle_deg(), 1e-9);
}

TEST(ServoAmplifier, AngleIsTheExactIntegralOfTheSpeed) {
  ServoAmplifier a = enabled_at(60.0);
  const double t = 2.0;
  a.update(at(t));
  const double tau = 0.3;
  EXPECT_NEAR(a.angle_deg(), 60.0 * (t - tau * (1 - std::exp(-t / tau))), 1e-9);
}

TEST(ServoAmplifier, NotEnabledMeansNoMotion) {
  ServoAmplifier a;
  a.update(at(0));
  a.write_set_point(90.0);
  a.update(at(2.0));
  EXPECT_DOUBLE_EQ(a.actual_speed_deg_s(), 0.0);
  EXPECT_FALSE(a.status().enabled());
  EXPECT_TRUE(a.status().ready());
}

TEST(ServoAmplifier, DisablingRunsTheDriveDown) {
  ServoAmplifier a = enabled_at(90.0);
  a.update(at(3.0));
  a.write_control(0);
  a.update(at(6.0));
  EXPECT_LT(std::fabs(a.actual_speed_deg_s()), 0.01);
  EXPECT_FALSE(a.status().moving());
}

TEST(ServoAmplifier, EarlierTimesAreIgnored) {
  ServoAmplifier a = enabled_at(90.0);
  a.update(at(1.0));
  const double v = a.actual_speed_deg_s();
  a.update(at(0.5));
  EXPECT_DOUBLE_EQ(a.actual_speed_deg_s(), v);
}

TEST(ServoAmplifier, SetPointBeyondTheDriveLimitIsClippedAndFlagged) {
  ServoAmplifierConfig c;
  c.max_speed_deg_s = 200.0;
  ServoAmplifier a = enabled_at(-500.0, c);
  EXPECT_DOUBLE_EQ(a.set_point_deg_s(), -200.0);
  EXPECT_TRUE(a.status().limited());
  a.write_set_point(100.0);
  EXPECT_FALSE(a.status().limited());
}

TEST(ServoAmplifier, InjectedFaultLatchesDisablesAndNeedsResetAndNewEnable) {
  ServoAmplifier a = enabled_at(90.0);
  a.update(at(1.0));
  a.inject_fault(mb::FaultCode::kFeedbackLoss);
  EXPECT_FALSE(a.enabled());
  EXPECT_TRUE(a.status().fault());
  EXPECT_FALSE(a.status().ready());
  EXPECT_EQ(a.status().fault_code, 3);
  a.write_control(mb::kCtlEnable);  // refused while latched
  EXPECT_FALSE(a.enabled());
  a.write_control(mb::kCtlFaultReset);
  EXPECT_EQ(a.fault_code(), 0);
  EXPECT_FALSE(a.enabled());
  EXPECT_EQ(a.holding()[mb::kRegControl], 0);  // the reset bit reads back as 0
  a.write_control(mb::kCtlEnable);
  EXPECT_TRUE(a.enabled());
}

TEST(ServoAmplifier, TemperatureRisesSlowlyWithSpeedAndTripsWhenHot) {
  ServoAmplifierConfig c;
  c.heating_c_per_deg_s = 0.2;  // 360 deg/s -> 25 + 72 = 97 °C steady, beyond the 85 °C trip
  c.thermal_time_constant_s = 10.0;
  ServoAmplifier a = enabled_at(360.0, c);
  a.update(at(1.0));
  EXPECT_GT(a.temperature_c(), c.ambient_c);
  EXPECT_LT(a.temperature_c(), c.ambient_c + 10.0);  // slow against the speed
  double t = 1.0;
  while (a.fault_code() == 0 && t < 120.0) a.update(at(t += 0.5));
  EXPECT_EQ(a.fault_code(), static_cast<std::uint16_t>(mb::FaultCode::kOverTemperature));
  EXPECT_FALSE(a.enabled());
  a.write_control(mb::kCtlFaultReset);  // still hot: the cause is not gone
  EXPECT_NE(a.fault_code(), 0);
  while (a.temperature_c() >= c.warning_c && t < 400.0) a.update(at(t += 1.0));
  a.write_control(mb::kCtlFaultReset);
  EXPECT_EQ(a.fault_code(), 0);
}

TEST(ServoAmplifier, HoldingRegistersReadBackWhatWasWritten) {
  ServoAmplifier a = enabled_at(-45.5);
  const auto h = a.holding();
  EXPECT_EQ(h[mb::kRegControl], mb::kCtlEnable);
  EXPECT_NEAR(mb::decode_fixed(h[mb::kRegSetPoint], mb::kSpeedLsbDegS), -45.5, 1e-9);
}

}  // namespace
}  // namespace yawscan::sim
