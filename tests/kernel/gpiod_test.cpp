// The libgpiod (uAPI v1) backend of GpioChip on a real kernel: a gpio-sim chip inside the
// kernel-HIL VM. Index-pulse edges with the kernel's CLOCK_MONOTONIC stamps, edge selection, the
// two outputs, lookup by name and label, a missing chip, and a chip that goes away.
#include <unistd.h>

#include <thread>

#include <gtest/gtest.h>

#include "gpio_sim.hpp"
#include "kernel_env.hpp"
#include "yawscan/drivers/clock.hpp"
#include "yawscan/drivers/gpio/gpio_chip.hpp"

namespace yawscan::test {
namespace {

using namespace std::chrono_literals;
using drivers::gpio::EdgeSelect;
using drivers::gpio::GpioEdge;

constexpr std::size_t kIndex = 0, kEnable = 1, kLamp = 2;

// Waits up to `patience` for at least `want` edges.
std::vector<GpioEdge> edges(drivers::gpio::GpioChip& chip, std::size_t want,
                            std::chrono::milliseconds patience = 10s) {
  std::vector<GpioEdge> got;
  std::array<GpioEdge, 16> batch{};
  const auto deadline = std::chrono::steady_clock::now() + patience;
  while (got.size() < want && std::chrono::steady_clock::now() < deadline) {
    const std::size_t n = chip.read_edges(batch);
    got.insert(got.end(), batch.begin(), batch.begin() + static_cast<std::ptrdiff_t>(n));
    if (n == 0) std::this_thread::sleep_for(1ms);
  }
  return got;
}

class Gpiod : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!kernel_hil()) GTEST_SKIP() << kNotInVm;
    static int n = 0;
    sim_ = std::make_unique<GpioSim>(
        "yawscan" + std::to_string(::getpid()) + "-" + std::to_string(++n), "yawscan-hil",
        std::vector<std::string>{"SCANDRIVE_INDEX", "SCANDRIVE_ENABLE", "STATUS_LAMP"});
    ASSERT_TRUE(sim_->ok()) << "gpio-sim did not come up";
    sim_->pull(kIndex, false);  // a known level before anyone requests the line
  }
  std::unique_ptr<GpioSim> sim_;
};

TEST_F(Gpiod, IndexEdgesArriveWithTheKernelsMonotonicStampsAndCountedInOrder) {
  auto chip = drivers::gpio::open_gpiod_chip(sim_->chip());
  ASSERT_TRUE(chip) << chip.error().message;
  auto index = (*chip)->request_edges("SCANDRIVE_INDEX", EdgeSelect::kRising);
  ASSERT_TRUE(index) << index.error().message;
  for (std::uint64_t i = 1; i <= 5; ++i) {
    const core::MonoTime before = drivers::mono_now();
    sim_->pull(kIndex, true);
    const core::MonoTime after = drivers::mono_now();
    const auto got = edges(**chip, 1);
    ASSERT_EQ(got.size(), 1u) << "pulse " << i;
    EXPECT_EQ(got[0].line, *index);
    EXPECT_TRUE(got[0].rising);
    EXPECT_EQ(got[0].seq, i);
    EXPECT_GE(got[0].time, before);  // stamped in the kernel while `pull` was written
    EXPECT_LE(got[0].time, after);
    sim_->pull(kIndex, false);  // a falling edge: not asked for
  }
  EXPECT_TRUE(edges(**chip, 1, 300ms).empty());  // the falling edges were not asked for
  EXPECT_FALSE((*chip)->lost());
}

TEST_F(Gpiod, FallingEdgesOnlyWhenAskedFor) {
  auto chip = drivers::gpio::open_gpiod_chip(sim_->chip());
  ASSERT_TRUE(chip) << chip.error().message;
  ASSERT_TRUE((*chip)->request_edges("SCANDRIVE_INDEX", EdgeSelect::kFalling));
  sim_->pull(kIndex, true);
  sim_->pull(kIndex, false);
  sim_->pull(kIndex, true);
  sim_->pull(kIndex, false);
  const auto got = edges(**chip, 2);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_FALSE(got[0].rising);
  EXPECT_FALSE(got[1].rising);
  EXPECT_LT(got[0].time, got[1].time);
}

TEST_F(Gpiod, OutputsDriveTheLinesFromTheirInitialValue) {
  auto chip = drivers::gpio::open_gpiod_chip(sim_->chip());
  ASSERT_TRUE(chip) << chip.error().message;
  auto enable = (*chip)->request_output("SCANDRIVE_ENABLE", true);
  ASSERT_TRUE(enable) << enable.error().message;
  auto lamp = (*chip)->request_output("STATUS_LAMP", false);
  ASSERT_TRUE(lamp) << lamp.error().message;
  EXPECT_EQ(sim_->value(kEnable), 1);
  EXPECT_EQ(sim_->value(kLamp), 0);
  ASSERT_TRUE((*chip)->set_output(*enable, false));
  ASSERT_TRUE((*chip)->set_output(*lamp, true));
  EXPECT_EQ(sim_->value(kEnable), 0);
  EXPECT_EQ(sim_->value(kLamp), 1);
  // A line held by one consumer is refused to another, with the line named.
  auto other = drivers::gpio::open_gpiod_chip(sim_->chip(), "other");
  ASSERT_TRUE(other) << other.error().message;
  auto again = (*other)->request_output("SCANDRIVE_ENABLE", true);
  ASSERT_FALSE(again);
  EXPECT_NE(again.error().message.find("SCANDRIVE_ENABLE"), std::string::npos)
      << again.error().message;
}

TEST_F(Gpiod, ChipsAreFoundByLabelAndAMissingChipOrLineIsNamed) {
  auto by_label = drivers::gpio::open_gpiod_chip("yawscan-hil");
  ASSERT_TRUE(by_label) << by_label.error().message;
  auto line = (*by_label)->request_edges("NO_SUCH_LINE", EdgeSelect::kRising);
  ASSERT_FALSE(line);
  EXPECT_NE(line.error().message.find("NO_SUCH_LINE"), std::string::npos) << line.error().message;
  auto missing = drivers::gpio::open_gpiod_chip("gpiochip99");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("gpiochip99"), std::string::npos)
      << missing.error().message;
  EXPECT_NE(missing.error().message.find(sim_->chip()), std::string::npos)  // the chips present
      << missing.error().message;
}

TEST_F(Gpiod, AChipThatGoesAwayIsReportedLost) {
  auto chip = drivers::gpio::open_gpiod_chip(sim_->chip());
  ASSERT_TRUE(chip) << chip.error().message;
  ASSERT_TRUE((*chip)->request_edges("SCANDRIVE_INDEX", EdgeSelect::kRising));
  auto enable = (*chip)->request_output("SCANDRIVE_ENABLE", true);
  ASSERT_TRUE(enable);
  sim_->live(false);  // the chip is unregistered under the open handles
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  std::array<GpioEdge, 4> batch{};
  while (!(*chip)->lost() && std::chrono::steady_clock::now() < deadline) {
    (void)(*chip)->read_edges(batch);
    (void)(*chip)->set_output(*enable, false);
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_TRUE((*chip)->lost());
}

}  // namespace
}  // namespace yawscan::test
