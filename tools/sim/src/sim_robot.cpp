// SimRobot (see header).
#include "yawscan/sim/sim_robot.hpp"

namespace yawscan::sim {

core::Expected<std::unique_ptr<SimRobot>> SimRobot::open(SimRobotConfig config) {
  std::unique_ptr<SimRobot> r(new SimRobot(std::move(config)));
  const SimRobotConfig& c = r->config_;
  auto hub = c.kernel_can ? CanHub::open_kernel(c.bus, c.seed) : CanHub::open(c.bus, c.seed);
  if (!hub) return tl::unexpected(hub.error());
  r->hub_ = std::move(*hub);
  auto servo = ModbusServoServer::open(c.servo);
  if (!servo) return tl::unexpected(servo.error());
  r->servo_ = std::move(*servo);
  auto gpio = SimGpioChip::open(c.gpio_chip, {c.index_line, c.enable_line, c.lamp_line});
  if (!gpio) return tl::unexpected(gpio.error());
  r->gpio_ = std::move(*gpio);

  ModbusServoServer* amp = r->servo_.get();
  SimGpioChip* chip = r->gpio_.get();
  const std::string index_line = c.index_line;
  auto index_edge = c.index_edge;
  if (!index_edge) {
    index_edge = [chip, index_line](core::MonoTime at, bool rising) {
      chip->edge(index_line, at, rising);
    };
  }
  r->drive_ = std::make_unique<ScanDriveSim>(
      c.drive, *r->hub_,
      [amp](core::MonoTime now) {
        const double angle = amp->angle_at(now);
        const auto st = amp->status();
        return MotorState{angle, st.actual_speed_deg_s, amp->enabled(), st.fault()};
      },
      std::move(index_edge));
  r->base_ = std::make_unique<BaseSim>(c.base, *r->hub_);  // listens: before the hub starts
  return r;
}

SimRobot::~SimRobot() { stop(); }

void SimRobot::start() {
  hub_->start();
  servo_->start();
  gpio_->start();
  drive_->start();
  base_->start();
}

void SimRobot::stop() {
  if (base_) base_->stop();
  if (drive_) drive_->stop();
  if (gpio_) gpio_->stop();
  if (servo_) servo_->stop();
  if (hub_) hub_->stop();
}

}  // namespace yawscan::sim
