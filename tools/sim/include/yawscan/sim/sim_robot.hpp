// The simulated robot's devices besides the LMS, wired together: the CAN hub, the scanDrive
// (encoder on CAN, turning at the servo amplifier's actual speed), its amplifier on Modbus, its
// index pulse and enable/lamp lines on a user-space GPIO chip, and the base on CAN. What the
// HIL tests and yawscan-sim start in-process; each part stays reachable for faults and truth.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "yawscan/core/error.hpp"
#include "yawscan/sim/base_sim.hpp"
#include "yawscan/sim/can_hub.hpp"
#include "yawscan/sim/modbus_servo_server.hpp"
#include "yawscan/sim/scan_drive_sim.hpp"
#include "yawscan/sim/sim_gpio_chip.hpp"

namespace yawscan::sim {

struct SimRobotConfig {
  std::string bus = "sim";        // the user-space CAN bus (can.interface, backend user)
  bool kernel_can = false;        // `bus` is a SocketCAN interface instead (vcan0)
  std::string gpio_chip = "sim";  // the user-space GPIO chip (gpio.chip, backend user)
  std::string index_line = "SCANDRIVE_INDEX";
  std::string enable_line = "SCANDRIVE_ENABLE";
  std::string lamp_line = "STATUS_LAMP";
  // Where the index pulse goes instead of the user-space chip (a gpio-sim line's `pull` in the
  // kernel-HIL VM); called on the drive's thread at the pulse's time.
  std::function<void(core::MonoTime, bool)> index_edge;
  ModbusServoServerConfig servo;
  ScanDriveSimConfig drive;
  BaseSimConfig base;
  std::uint32_t seed = 1;
};

class SimRobot {
 public:
  static core::Expected<std::unique_ptr<SimRobot>> open(SimRobotConfig config);
  ~SimRobot();
  void start();
  void stop();

  CanHub& hub() { return *hub_; }
  ModbusServoServer& servo() { return *servo_; }
  SimGpioChip& gpio() { return *gpio_; }
  ScanDriveSim& drive() { return *drive_; }
  BaseSim& base() { return *base_; }
  const SimRobotConfig& config() const { return config_; }

 private:
  explicit SimRobot(SimRobotConfig config) : config_(std::move(config)) {}

  SimRobotConfig config_;
  std::unique_ptr<CanHub> hub_;
  std::unique_ptr<ModbusServoServer> servo_;
  std::unique_ptr<SimGpioChip> gpio_;
  std::unique_ptr<ScanDriveSim> drive_;
  std::unique_ptr<BaseSim> base_;
};

}  // namespace yawscan::sim
