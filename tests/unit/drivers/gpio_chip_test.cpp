// The GPIO backends' failures a user meets first: a chip that is not there names itself, what
// is there and the fix (this machine has no /dev/gpiochip*, so the libgpiod backend is exercised
// up to the open); and the kernel-version rule for CLOCK_MONOTONIC event stamps.
#include "yawscan/drivers/gpio/gpio_chip.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace yawscan::drivers::gpio {
namespace {

using ::testing::HasSubstr;

TEST(GpiodChip, MissingChipIsNotFoundAndNamesTheChipAndTheFix) {
  auto chip = open_gpiod_chip("gpiochip-yawscan-test-missing");
  ASSERT_FALSE(chip.has_value());
  EXPECT_EQ(chip.error().code, core::ErrorCode::kNotFound);
  const std::string& m = chip.error().message;
  EXPECT_THAT(m, HasSubstr("'gpiochip-yawscan-test-missing' not found"));
  EXPECT_THAT(m, HasSubstr("chips present:"));
  EXPECT_THAT(m, HasSubstr("gpio.chip"));
  EXPECT_THAT(m, HasSubstr("gpiodetect"));
  EXPECT_THAT(m, HasSubstr("gpio.backend"));
}

TEST(GpiodChip, TheFactoryPicksTheBackend) {
  auto kernel = open_gpio_chip(GpioBackendKind::kGpiod, "gpiochip-yawscan-test-missing");
  ASSERT_FALSE(kernel.has_value());
  EXPECT_THAT(kernel.error().message, HasSubstr("gpiodetect"));
  auto user = open_gpio_chip(GpioBackendKind::kUser, "gpiochip-yawscan-test-missing");
  ASSERT_FALSE(user.has_value());
  EXPECT_THAT(user.error().message, HasSubstr("@yawscan/gpio/gpiochip-yawscan-test-missing"));
}

TEST(UserGpioChip, UnservedChipIsNotFoundAndNamesItsAddressAndTheFix) {
  auto chip = open_user_gpio_chip("nobody-serves-this");
  ASSERT_FALSE(chip.has_value());
  EXPECT_EQ(chip.error().code, core::ErrorCode::kNotFound);
  EXPECT_THAT(chip.error().message, HasSubstr("'nobody-serves-this' is not served"));
  EXPECT_THAT(chip.error().message, HasSubstr("@yawscan/gpio/nobody-serves-this"));
  EXPECT_THAT(chip.error().message, HasSubstr("start the simulator"));
}

TEST(UserGpioChip, AddressIsUnderYawscanGpio) {
  EXPECT_EQ(user_chip_address("sim"), "yawscan/gpio/sim");
}

TEST(GpioKernel, EventStampsAreMonotonicFromLinux57) {
  EXPECT_TRUE(kernel_stamps_events_monotonic("6.1.0-58-amd64"));
  EXPECT_TRUE(kernel_stamps_events_monotonic("5.7.0"));
  EXPECT_TRUE(kernel_stamps_events_monotonic("5.10.0-28-arm64"));
  EXPECT_TRUE(kernel_stamps_events_monotonic("6.18.44-fc-v1607"));
  EXPECT_FALSE(kernel_stamps_events_monotonic("5.6.19"));
  EXPECT_FALSE(kernel_stamps_events_monotonic("4.19.0-20-armmp"));
  EXPECT_TRUE(kernel_stamps_events_monotonic("weird"));  // unparsable: assumed new
}

}  // namespace
}  // namespace yawscan::drivers::gpio
