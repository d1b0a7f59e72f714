// The whole scanDrive/base chain as on the robot: the simulated drive, amplifier, GPIO chip and
// base (in this process, over the user-space CAN bus, Modbus TCP and the user-space GPIO chip)
// against the real yawscand and yawscanctl processes. The daemon must report drive angle, wheel
// and gyro samples at their rates with aligned times, control the drive through Modbus, check the
// encoder zero at every index pulse, drive the base, and recover, counted and logged, from every
// fault the simulator injects.
#include <signal.h>

#include <cmath>
#include <sstream>

#include <gmock/gmock.h>

#include "daemon_fixture.hpp"
#include "yawscan/sim/sim_clock.hpp"
#include "yawscan/sim/sim_robot.hpp"

namespace yawscan::test {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;

double wrap180(double deg) { return deg - 360.0 * std::floor((deg + 180.0) / 360.0); }

class RobotHil : public DaemonFixture {
 protected:
  void SetUp() override {
    DaemonFixture::SetUp();
    static int test_number = 0;  // names must be short (a GPIO chip's is at most 63 bytes)
    name_ = "hil" + std::to_string(::getpid()) + "-" + std::to_string(++test_number);
    open_robot(0);
    write_config();
  }
  void TearDown() override {
    DaemonFixture::TearDown();  // the daemon first: it leaves the drive stopped
    robot_.reset();
  }

  void open_robot(int port) {
    sim::SimRobotConfig c;
    c.bus = name_;
    c.gpio_chip = name_;
    c.servo.port = port;
    c.drive.drift_ppm = 100.0;
    c.drive.jitter_us = 500.0;
    c.drive.clock_start_us = 4'294'000'000.0;  // the drive clock wraps ~1 s in
    auto r = sim::SimRobot::open(c);
    ASSERT_TRUE(r) << r.error().message;
    robot_ = std::move(*r);
    robot_->start();
  }

  void write_config() {
    std::ostringstream y;
    y << "daemon: {control_socket: " << socket_ << "}\n"
      << "lms: {enabled: false}\n"
      << "supervisor: {check_period_ms: 20, stall_timeout_ms: 5000}\n"
      << "memory: {prefault_heap_mib: 4}\n"
      << "stream: {port: 0}\n"
      << "threads:\n  lms_rx: {priority: 12}\n  can_rx: {priority: 12}\n"
      << "  gpio_rx: {priority: 11}\n  assembler: {priority: 10}\n"
      << "can: {backend: user, interface: " << name_ << ", reconnect_ms: 100, silent_ms: 150}\n"
      << "gpio: {backend: user, chip: " << name_ << ", reconnect_ms: 100}\n"
      << "servo: {transport: tcp, port: " << robot_->servo().port()
      << ", poll_ms: 50, timeout_ms: 100, retries: 1, reconnect_ms: 200, speed_deg_s: 360}\n";
    write(y.str());
  }

  // A status field by JSON pointer, or null.
  nlohmann::json at(const std::string& pointer) {
    const nlohmann::json s = status();
    const nlohmann::json::json_pointer p(pointer);
    return s.contains(p) ? s[p] : nlohmann::json(nullptr);
  }
  double number(const std::string& pointer) {
    const nlohmann::json v = at(pointer);
    return v.is_number() ? v.get<double>() : std::nan("");
  }
  bool until(const std::function<bool()>& f) { return eventually(f, kPatience); }
  bool clock_locked() { return at("/assembler/drive/clock/locked") == true; }

  std::string name_;
  std::unique_ptr<sim::SimRobot> robot_;
};

TEST_F(RobotHil, ReportsDriveWheelsAndGyroAtTheirRatesWithAlignedTimes) {
  start();
  // The rates and the drive clock's drift are estimated over a few seconds: under a sanitizer on
  // a loaded 2-core machine a stall can put a burst or a gap into one window, so they are waited
  // for (they must settle in range), not sampled once.
  auto rate = [&](const char* frame) {
    return number(std::string("/devices/can/frames/") + frame + "/rate_hz");
  };
  auto in_range = [](double v, double lo, double hi) { return v > lo && v < hi; };
  ASSERT_TRUE(until([&] {
    // Loose drift bound: the 2 s window holds few undelayed frames (the unit test pins the
    // accuracy on synthetic data).
    return in_range(rate("drive"), 500, 1100) && in_range(rate("wheels"), 50, 110) &&
           in_range(rate("gyro"), 100, 220) && clock_locked() &&
           in_range(number("/assembler/drive/clock/drift_ppm"), 40.0, 160.0);
  })) << status().dump(1);
  const nlohmann::json s = status();
  const auto& f = s["devices"]["can"]["frames"];
  std::printf(
      "rates: drive %.1f Hz, wheels %.1f Hz, gyro %.1f Hz, incline %.1f Hz, sonar %.1f Hz; "
      "drift %.1f ppm\n",
      f["drive"]["rate_hz"].get<double>(), f["wheels"]["rate_hz"].get<double>(),
      f["gyro"]["rate_hz"].get<double>(), f["incline"]["rate_hz"].get<double>(),
      f["sonar"]["rate_hz"].get<double>(),
      s["assembler"]["drive"]["clock"]["drift_ppm"].get<double>());

  // The daemon's aligned (time, angle) pairs against the simulator's true angle at that time.
  double worst = 0.0;
  for (int i = 0; i < 10; ++i) {
    const nlohmann::json d = at("/assembler/drive");
    const core::MonoTime t = core::mono_from_ns(d["time_ns"].get<std::int64_t>());
    const auto truth = robot_->drive().angle_at(t);
    ASSERT_TRUE(truth.has_value()) << d.dump();
    worst = std::max(worst, std::abs(wrap180(d["angle_deg"].get<double>() - *truth)));
  }
  std::printf("aligned drive angle vs. truth at 360 deg/s: worst %.3f deg\n", worst);
  EXPECT_LT(worst, 0.5);  // 1.4 ms at 360 deg/s; alignment is good to ~0.1 ms
  EXPECT_TRUE(s["assembler"]["odometry"]["gyro_samples"].get<int>() > 0);
  EXPECT_EQ(s["assembler"]["odometry"]["sonar_m"].size(), 8u);
}

TEST_F(RobotHil, ControlsTheDriveSpeedThroughModbus) {
  start();
  ASSERT_TRUE(until([&] { return at("/devices/servo/state") == "connected"; })) << log();
  EXPECT_TRUE(until([&] { return robot_->servo().enabled(); }));
  EXPECT_TRUE(until([&] { return robot_->gpio().output("SCANDRIVE_ENABLE"); }));

  const CommandResult r = ctl("drive speed 180");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(until([&] { return robot_->servo().set_point_deg_s() == 180.0; }));
  ASSERT_TRUE(until([&] { return std::abs(number("/assembler/drive/speed_deg_s") - 180.0) < 5.0; }))
      << status()["assembler"].dump(1);

  ASSERT_EQ(ctl("drive disable").code, 0);
  EXPECT_TRUE(until([&] { return !robot_->servo().enabled(); }));
  EXPECT_TRUE(until([&] { return !robot_->gpio().output("SCANDRIVE_ENABLE"); }));
  ASSERT_TRUE(until([&] { return std::abs(number("/assembler/drive/speed_deg_s")) < 1.0; }));
  ASSERT_EQ(ctl("drive enable").code, 0);
  EXPECT_TRUE(until([&] { return robot_->gpio().output("SCANDRIVE_ENABLE"); }));

  const CommandResult too_fast = ctl("drive speed 1000");
  EXPECT_NE(too_fast.code, 0);
  EXPECT_THAT(too_fast.output, HasSubstr("max_speed_deg_s"));
}

TEST_F(RobotHil, ChecksTheEncoderZeroAtEveryIndexPulseAndCountsAMissingOne) {
  start();
  ASSERT_TRUE(until([&] { return number("/assembler/drive/index/checked") >= 2; }))
      << status()["assembler"].dump(1);
  nlohmann::json index = at("/assembler/drive/index");
  EXPECT_EQ(index["mismatches"], 0);
  EXPECT_LT(index["max_error_deg"].get<double>(), 0.2) << index.dump();
  std::printf("index pulse vs. encoder zero: max %.3f deg\n", index["max_error_deg"].get<double>());
  EXPECT_TRUE(until([&] { return robot_->gpio().output("STATUS_LAMP"); }));

  robot_->drive().set_index_missing(true);  // 1 rev/s: two revolutions without a pulse
  ASSERT_TRUE(until([&] { return number("/assembler/drive/index/missing") >= 1; }));
  robot_->drive().set_index_missing(false);
  const double checked = number("/assembler/drive/index/checked");
  ASSERT_TRUE(until([&] { return number("/assembler/drive/index/checked") > checked; }));
  EXPECT_TRUE(until([&] { return log().find("index pulse missing") != std::string::npos; }));
}

TEST_F(RobotHil, SurvivesEachInjectedFaultWithACountedLoggedRecovery) {
  start();
  ASSERT_TRUE(until([&] { return clock_locked(); }));

  // Frame loss: counted by sequence gaps, the clock stays locked.
  robot_->hub().set_loss(0.05);
  ASSERT_TRUE(until([&] { return number("/devices/can/frames/drive/lost") > 10; }));
  robot_->hub().set_loss(0.0);
  EXPECT_TRUE(until([&] { return clock_locked(); }));

  // A silent bus: reported, logged, and over when frames come back.
  robot_->hub().set_silent(true);
  ASSERT_TRUE(until([&] { return at("/devices/can/silent") == true; }));
  robot_->hub().set_silent(false);
  ASSERT_TRUE(until([&] { return at("/devices/can/silent") == false; }));
  EXPECT_GE(number("/devices/can/silences"), 1);
  EXPECT_TRUE(until([&] { return log().find("CAN bus talking again") != std::string::npos; }));

  // A Modbus timeout: the link is lost, then found again.
  robot_->servo().set_silent(true);
  ASSERT_TRUE(until([&] { return at("/devices/servo/state") == "lost"; })) << log();
  EXPECT_GE(number("/devices/servo/timeouts"), 1);
  robot_->servo().set_silent(false);
  ASSERT_TRUE(until([&] { return at("/devices/servo/state") == "connected"; })) << log();
  EXPECT_GE(number("/devices/servo/reconnects"), 1);

  // The drive reboots: its clock starts over, the alignment restarts and locks again.
  robot_->drive().restart();
  ASSERT_TRUE(until([&] { return number("/assembler/drive/clock/restarts") >= 1; }));
  ASSERT_TRUE(until([&] { return clock_locked(); }));
  EXPECT_TRUE(until([&] { return log().find("scanDrive clock restarted") != std::string::npos; }));
  EXPECT_GE(number("/devices/can/frames/drive/restarts"), 1);  // its sequence counter, too
}

TEST_F(RobotHil, ReopensEveryDeviceWhenTheSimulatorComesBack) {
  start();
  ASSERT_TRUE(until([&] {
    return at("/devices/can/state") == "open" && at("/devices/gpio/state") == "connected" &&
           at("/devices/servo/state") == "connected";
  })) << status()["devices"].dump(1);
  const int port = robot_->servo().port();
  robot_.reset();  // every device vanishes
  ASSERT_TRUE(until([&] {
    return at("/devices/can/state") != "open" && at("/devices/gpio/state") != "connected" &&
           at("/devices/servo/state") != "connected";
  })) << status()["devices"].dump(1);
  open_robot(port);
  ASSERT_TRUE(until([&] {
    return at("/devices/can/state") == "open" && at("/devices/gpio/state") == "connected" &&
           at("/devices/servo/state") == "connected" &&
           number("/devices/can/frames/drive/rate_hz") > 0;
  })) << status()["devices"].dump(1)
      << log();
  EXPECT_GE(number("/devices/can/reopens"), 1);
  EXPECT_GE(number("/devices/gpio/reconnects"), 1);
  EXPECT_GE(number("/devices/servo/reconnects"), 1);
  EXPECT_TRUE(until([&] { return robot_->servo().enabled(); }));  // the wanted state again
}

TEST_F(RobotHil, DrivesTheBaseTracksItByDeadReckoningAndStopsWhenCommandsStop) {
  start();
  // Standing still first: the daemon learns the gyro's bias.
  ASSERT_TRUE(until([&] { return number("/assembler/odometry/gyro_samples") > 400; }));
  ASSERT_EQ(ctl("base velocity 0.5 0.3").code, 0);
  ASSERT_TRUE(until([&] { return robot_->base().pose().x_m > 1.0; }));
  ASSERT_EQ(ctl("base stop").code, 0);
  ASSERT_TRUE(until([&] { return std::abs(robot_->base().pose().v_m_s) < 1e-6; }));
  const sim::BasePose truth = robot_->base().pose();
  ASSERT_TRUE(until([&] {
    return number("/assembler/odometry/distance_m") > 1.0 &&
           std::abs(number("/assembler/odometry/age_s")) < 0.5;
  }));
  const nlohmann::json o = at("/assembler/odometry");
  std::printf(
      "dead reckoning after %.2f m: x %.3f (true %.3f), y %.3f (true %.3f), yaw %.2f deg "
      "(true %.2f)\n",
      o["distance_m"].get<double>(), o["x_m"].get<double>(), truth.x_m, o["y_m"].get<double>(),
      truth.y_m, o["yaw_deg"].get<double>(), truth.yaw_rad * 180 / M_PI);
  EXPECT_NEAR(o["x_m"].get<double>(), truth.x_m, 0.05);
  EXPECT_NEAR(o["y_m"].get<double>(), truth.y_m, 0.05);
  EXPECT_NEAR(o["yaw_deg"].get<double>(), truth.yaw_rad * 180 / M_PI, 2.0);

  // Emergency stop: latched in the base until released, whatever is commanded meanwhile.
  ASSERT_EQ(ctl("base estop").code, 0);
  ASSERT_TRUE(until([&] { return at("/devices/can/base/estop") == true; }));
  ASSERT_EQ(ctl("base velocity 0.5 0").code, 0);
  EXPECT_TRUE(robot_->base().counters().estop_latched);
  EXPECT_LT(std::abs(robot_->base().pose().v_m_s), 1e-6);
  ASSERT_EQ(ctl("base release").code, 0);
  ASSERT_TRUE(until([&] { return robot_->base().pose().v_m_s > 0.2; }));

  // The daemon dies: the heartbeat stops, and so does the base.
  daemon_->signal(SIGKILL);
  ASSERT_TRUE(daemon_->wait_exit(kPatience).has_value());
  ASSERT_TRUE(until([&] { return robot_->base().counters().command_timeouts >= 1; }));
  ASSERT_TRUE(until([&] { return std::abs(robot_->base().pose().v_m_s) < 1e-6; }));
}

}  // namespace
}  // namespace yawscan::test
