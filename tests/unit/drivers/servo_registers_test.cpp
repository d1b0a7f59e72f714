// The servo amplifier's register codec: fixed-point units, signedness, saturation, bits.
#include "yawscan/drivers/modbus/servo_registers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace yawscan::drivers::modbus {
namespace {

TEST(ServoRegisters, SpeedIsSignedTenthsOfADegreePerSecond) {
  EXPECT_EQ(encode_fixed(90.0, kSpeedLsbDegS), 900);
  EXPECT_EQ(encode_fixed(-90.0, kSpeedLsbDegS), 0xFC7C);  // -900 two's complement
  EXPECT_DOUBLE_EQ(decode_fixed(0xFC7C, kSpeedLsbDegS), -90.0);
  EXPECT_NEAR(decode_fixed(encode_fixed(12.34, kSpeedLsbDegS), kSpeedLsbDegS), 12.3, 1e-9);
}

TEST(ServoRegisters, FixedPointRoundsToTheNearestLsb) {
  EXPECT_EQ(encode_fixed(0.04, 0.1), 0);
  EXPECT_EQ(encode_fixed(0.06, 0.1), 1);
  EXPECT_EQ(encode_fixed(-0.06, 0.1), 0xFFFF);
}

TEST(ServoRegisters, FixedPointSaturatesAtTheInt16RangeAndMapsNanToZero) {
  EXPECT_EQ(encode_fixed(1e9, 0.1), 0x7FFF);
  EXPECT_EQ(encode_fixed(-1e9, 0.1), 0x8000);
  EXPECT_EQ(encode_fixed(std::numeric_limits<double>::infinity(), 0.1), 0x7FFF);
  EXPECT_EQ(encode_fixed(std::nan(""), 0.1), 0);
  EXPECT_NEAR(decode_fixed(0x7FFF, kSpeedLsbDegS), kMaxEncodableSpeedDegS, 1e-9);
}

TEST(ServoRegisters, CommandRoundTripsThroughTheHoldingBlock) {
  const ServoCommand c{true, false, -123.4};
  const HoldingBlock b = encode_command(c);
  EXPECT_EQ(b[kRegControl], kCtlEnable);
  const ServoCommand d = decode_command(b);
  EXPECT_TRUE(d.enable);
  EXPECT_FALSE(d.fault_reset);
  EXPECT_NEAR(d.speed_deg_s, -123.4, 1e-9);
  EXPECT_EQ(encode_command({false, true, 0.0})[kRegControl], kCtlFaultReset);
}

TEST(ServoRegisters, StatusBlockDecodesBitsFaultTemperatureAndSpeed) {
  InputBlock b{};
  b[kRegStatus] = kStReady | kStEnabled | kStAtSpeed | kStMoving;
  b[kRegFaultCode] = 0;
  b[kRegTemperature] = 415;     // 41.5 °C
  b[kRegActualSpeed] = 0xFF9C;  // -10.0 deg/s
  const ServoStatus s = decode_status(b);
  EXPECT_TRUE(s.ready());
  EXPECT_TRUE(s.enabled());
  EXPECT_TRUE(s.at_speed());
  EXPECT_TRUE(s.moving());
  EXPECT_FALSE(s.fault());
  EXPECT_FALSE(s.warning());
  EXPECT_FALSE(s.limited());
  EXPECT_NEAR(s.temperature_c, 41.5, 1e-9);
  EXPECT_NEAR(s.actual_speed_deg_s, -10.0, 1e-9);
  EXPECT_EQ(encode_status(s), b);
}

TEST(ServoRegisters, NegativeTemperaturesSurvive) {
  ServoStatus s;
  s.temperature_c = -12.5;
  EXPECT_NEAR(decode_status(encode_status(s)).temperature_c, -12.5, 1e-9);
}

TEST(ServoRegisters, FaultCodesHaveNames) {
  EXPECT_STREQ(fault_name(0), "none");
  EXPECT_STREQ(fault_name(static_cast<std::uint16_t>(FaultCode::kOverTemperature)),
               "over temperature");
  EXPECT_STREQ(fault_name(static_cast<std::uint16_t>(FaultCode::kFollowingError)),
               "following error");
  EXPECT_STREQ(fault_name(999), "unknown");
}

TEST(ServoRegisters, BitsAreDistinct) {
  const std::uint16_t all[] = {kStReady, kStEnabled, kStAtSpeed, kStMoving,
                               kStFault, kStWarning, kStLimited};
  std::uint16_t seen = 0;
  for (auto b : all) {
    EXPECT_EQ(seen & b, 0);
    seen = static_cast<std::uint16_t>(seen | b);
  }
  EXPECT_NE(kCtlEnable, kCtlFaultReset);
}

}  // namespace
}  // namespace yawscan::drivers::modbus
