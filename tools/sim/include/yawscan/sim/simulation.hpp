// The whole simulated robot in a world (yawscan-sim): the world and its ray caster; the LMS 291
// on a pty seeing the world from its true pose at each beam's time; the scanDrive, amplifier,
// GPIO chip and base of SimRobot, the base driving the world's route over its floors with the
// odometry error model and sonar ray cast into it; and the ground truth, written atomically to
// OUT/ground_truth/ when the run stops (docs/worlds.md "Ground truth").
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "yawscan/core/error.hpp"
#include "yawscan/core/scanner_geometry.hpp"
#include "yawscan/sim/lms_pty.hpp"
#include "yawscan/sim/sim_robot.hpp"
#include "yawscan/sim/world/ray_caster.hpp"
#include "yawscan/sim/world/world.hpp"
#include "yawscan/sim/world_scene.hpp"

namespace yawscan::sim {

struct SimulationConfig {
  std::string world = "office";  // a shipped world's name or a file
  std::uint32_t seed = 1;
  std::string out_dir = "yawscan-sim-out";
  std::string name = "sim";     // the CAN bus's and the GPIO chip's names
  std::string lms_link;         // the pty's symlink; default OUT/lms291
  int modbus_port = 0;          // on 127.0.0.1; 0: any free port
  bool scripted = true;         // drive the world's route (false: follow CAN velocity commands)
  double route_delay_s = 0;     // stand still this long first (the daemon starts, learns gyro bias)
  double route_speed_m_s = 0;   // > 0: overrides the route's speed
  double route_turn_deg_s = 0;  // > 0: overrides the route's turn rate
  core::ScanPattern pattern = core::ScanPattern::kYawing;
  // Systematic errors of this robot's scanner (paper 001), for the daemon to calibrate away.
  double axis_roll_deg = 0.0;   // the drive axis tilted about the base's x axis
  double axis_pitch_deg = 0.0;  // ... and its y axis
  double range_bias_m = 0.0;    // every range measured this much too long
};

class Simulation {
 public:
  static core::Expected<std::unique_ptr<Simulation>> open(SimulationConfig config);
  ~Simulation();
  void start();
  // Stops every device and writes the ground truth (also on destruction, if not yet done).
  core::Expected<void> stop();

  nlohmann::json endpoints() const;  // the first line yawscan-sim prints
  nlohmann::json status() const;     // the status lines
  SimRobot& robot() { return *robot_; }
  const world::World& world() const { return world_; }
  const ScannerTruth& truth() const { return truth_; }
  LmsPty& lms() { return *lms_; }

 private:
  explicit Simulation(SimulationConfig config) : config_(std::move(config)) {}
  void record();  // the trajectory thread: the true scanner pose at 100 Hz
  core::Expected<void> write_ground_truth();

  SimulationConfig config_;
  world::World world_;
  std::unique_ptr<world::RayCaster> caster_;
  std::unique_ptr<SimRobot> robot_;
  ScannerTruth truth_;
  std::unique_ptr<WorldScene> scene_;
  std::unique_ptr<LmsPty> lms_;
  core::MonoTime epoch_{};
  mutable std::mutex trajectory_mutex_;
  std::string trajectory_;  // trajectory.csv rows
  std::size_t trajectory_rows_ = 0;
  std::atomic<bool> running_{false};
  bool written_ = false;
  std::thread recorder_;
};

}  // namespace yawscan::sim
