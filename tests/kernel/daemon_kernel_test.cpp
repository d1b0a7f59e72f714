// One HIL run of the real yawscand on the kernel backends, inside the kernel-HIL VM: the
// simulated scanDrive and base on vcan0 (can.backend socketcan), the index pulse and the enable
// and lamp lines on a gpio-sim chip found by its label (gpio.backend gpiod), the amplifier on
// Modbus TCP. The daemon must hear the drive, wheels and gyro with kernel stamps, lock the drive
// clock, check the encoder zero at the kernel-stamped index pulses and drive the enable line.
#include <unistd.h>

#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "../hil/daemon_fixture.hpp"
#include "gpio_sim.hpp"
#include "kernel_env.hpp"
#include "yawscan/sim/sim_robot.hpp"

namespace yawscan::test {
namespace {

using namespace std::chrono_literals;

constexpr std::size_t kIndex = 0, kEnable = 1;
// Everything in the VM runs ~10x slower under TCG: generous waits, loose figures.
constexpr auto kVmPatience = std::chrono::seconds(120);

class DaemonOnKernel : public DaemonFixture {
 protected:
  void SetUp() override {
    if (!kernel_hil()) GTEST_SKIP() << kNotInVm;
    DaemonFixture::SetUp();
    gpio_ = std::make_unique<GpioSim>(
        "robot" + std::to_string(::getpid()), "yawscan-robot",
        std::vector<std::string>{"SCANDRIVE_INDEX", "SCANDRIVE_ENABLE", "STATUS_LAMP"});
    ASSERT_TRUE(gpio_->ok());
    gpio_->pull(kIndex, false);
    sim::SimRobotConfig c;
    c.bus = can_interface();
    c.kernel_can = true;
    c.gpio_chip = "k" + std::to_string(::getpid());  // the user-space chip, unused here
    GpioSim* g = gpio_.get();
    c.index_edge = [g](core::MonoTime, bool rising) { g->pull(kIndex, rising); };
    auto r = sim::SimRobot::open(c);
    ASSERT_TRUE(r) << r.error().message;
    robot_ = std::move(*r);
    robot_->start();
    std::ostringstream y;
    y << "daemon: {control_socket: " << socket_ << "}\n"
      << "lms: {enabled: false}\n"
      << "supervisor: {check_period_ms: 50, stall_timeout_ms: 20000}\n"
      << "memory: {prefault_heap_mib: 4}\n"
      << "stream: {port: 0}\n"
      << "can: {backend: socketcan, interface: " << can_interface()
      << ", reconnect_ms: 100, silent_ms: 2000}\n"
      << "gpio: {backend: gpiod, chip: yawscan-robot, reconnect_ms: 100}\n"
      << "servo: {transport: tcp, port: " << robot_->servo().port()
      << ", poll_ms: 50, timeout_ms: 1000, retries: 2, reconnect_ms: 200, speed_deg_s: 360}\n";
    write(y.str());
  }
  void TearDown() override {
    if (!kernel_hil()) return;
    DaemonFixture::TearDown();
    robot_.reset();
    gpio_.reset();
  }

  double number(const nlohmann::json& s, const std::string& pointer) {
    const nlohmann::json::json_pointer p(pointer);
    return s.contains(p) && s[p].is_number() ? s[p].get<double>() : std::nan("");
  }

  std::unique_ptr<GpioSim> gpio_;
  std::unique_ptr<sim::SimRobot> robot_;
};

TEST_F(DaemonOnKernel, HearsTheDriveAndBaseOnVcanAndTheIndexOnGpioSim) {
  start();
  nlohmann::json s;
  const bool settled = eventually(
      [&] {
        s = status();
        return s.value("/devices/can/state"_json_pointer, std::string()) == "open" &&
               s.value("/devices/gpio/state"_json_pointer, std::string()) == "connected" &&
               number(s, "/devices/can/frames/drive/rate_hz") > 100 &&
               number(s, "/devices/can/frames/wheels/rate_hz") > 10 &&
               number(s, "/devices/can/frames/gyro/rate_hz") > 20 &&
               s.value("/assembler/drive/clock/locked"_json_pointer, false) &&
               number(s, "/assembler/drive/index/checked") >= 3;
      },
      kVmPatience);
  ASSERT_TRUE(settled) << s.dump(1) << log();
  const auto& f = s["devices"]["can"]["frames"];
  std::printf(
      "in the VM: drive %.0f Hz, wheels %.0f Hz, gyro %.0f Hz; %.1f deg/s, index period %.3f s, "
      "last error %.2f deg, max %.2f deg\n",
      f["drive"]["rate_hz"].get<double>(), f["wheels"]["rate_hz"].get<double>(),
      f["gyro"]["rate_hz"].get<double>(), number(s, "/assembler/drive/speed_deg_s"),
      number(s, "/devices/gpio/period_s"), number(s, "/assembler/drive/index/last_error_deg"),
      number(s, "/assembler/drive/index/max_error_deg"));
  EXPECT_EQ(s["devices"]["can"]["backend"], "socketcan") << s["devices"]["can"].dump();
  EXPECT_EQ(s["devices"]["gpio"]["backend"], "gpiod");
  // One pulse per revolution, stamped by the kernel: the period is the turn's at the drive's
  // speed (the daemon matches it to the scanner's mode: 75 deg/s for 4.8 s scans).
  const double speed = std::abs(number(s, "/assembler/drive/speed_deg_s"));
  ASSERT_GT(speed, 10.0);
  EXPECT_NEAR(number(s, "/devices/gpio/period_s"), 360.0 / speed, 0.05 * 360.0 / speed);
  // The kernel stamps the pulse when the simulator writes `pull`, a tick (1 ms) or a TCG stall
  // after the crossing: within a few degrees of the encoder zero.
  EXPECT_LT(std::abs(number(s, "/assembler/drive/index/last_error_deg")), 10.0);
  EXPECT_EQ(number(s, "/devices/gpio/lost_edges"), 0.0);

  // The enable line follows the daemon through the chip's `value`.
  ASSERT_TRUE(eventually([&] { return gpio_->value(kEnable) == 1; }, kVmPatience)) << log();
  ASSERT_EQ(ctl("drive disable").code, 0);
  EXPECT_TRUE(eventually([&] { return gpio_->value(kEnable) == 0; }, kVmPatience));
  EXPECT_TRUE(eventually([&] { return !robot_->servo().enabled(); }, kVmPatience));
  ASSERT_EQ(ctl("drive enable").code, 0);
  EXPECT_TRUE(eventually([&] { return gpio_->value(kEnable) == 1; }, kVmPatience));
}

}  // namespace
}  // namespace yawscan::test
