// The simulated robot base (ATRV-like skid steer) on the CAN hub: in kCommands mode it follows
// velocity commands, stopping when they stop for command_timeout (the heartbeat); in kScripted
// mode it drives its route itself; an emergency stop (latched until released) stops it in both.
// BaseModel (base_model.hpp) moves it over the floor at a fixed 1 kHz tick with the odometry
// error model; it publishes wheel counts, gyro, inclinometer and sonar at their rates and keeps
// a history of its true 3D pose and the record of every odometry error applied.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "yawscan/core/time.hpp"
#include "yawscan/sim/base_model.hpp"
#include "yawscan/sim/can_hub.hpp"
#include "yawscan/sim/route_follower.hpp"

namespace yawscan::sim {

class BaseSim {
 public:
  struct Counters {
    std::uint64_t commands = 0;  // also counted (and ignored) in kScripted mode
    std::uint64_t command_timeouts = 0;
    std::uint64_t estops = 0;
    std::uint64_t frames = 0;
    bool estop_latched = false;
    bool timed_out = true;                // no command yet
    std::uint64_t ticks = 0;              // model ticks run (1 kHz)
    std::uint64_t late_ticks = 0;         // ticks run late to catch up with the clock
    std::uint64_t waypoints_reached = 0;  // kScripted
    bool route_done = false;              // kScripted: a non-looping route is finished
  };

  BaseSim(BaseSimConfig config, CanHub& hub);  // listens on the hub: construct before hub.start()
  ~BaseSim();
  void start();
  void stop();
  BasePose pose() const;
  Counters counters() const;

  // The true pose at `t`, interpolated in the 1 kHz history (the last config.history_s); none
  // outside it. Thread-safe.
  std::optional<BasePose> pose_at(core::MonoTime t) const;
  // The history after `after`, thinned to at least `spacing` apart (trajectory.csv: call
  // periodically with the last time returned). Thread-safe.
  std::vector<TimedBasePose> poses_since(core::MonoTime after,
                                         core::Nanos spacing = std::chrono::milliseconds(10)) const;
  BaseModel::Odometry odometry() const;
  // Every odometry error applied so far, as odometry_errors.csv (docs/worlds.md).
  std::string odometry_errors_csv() const;
  std::vector<OdometryErrorRecord> odometry_error_records() const;

 private:
  void on_frame(const drivers::can::CanRx& rx);
  void run();
  void tick(core::MonoTime now, double dt);
  void publish(core::MonoTime now);

  BaseSimConfig config_;
  CanHub& hub_;
  mutable std::mutex mutex_;  // everything below vs. the hub thread and the accessors
  BaseModel model_;
  std::unique_ptr<RouteFollower> follower_;  // kScripted
  double cmd_v_ = 0.0, cmd_omega_ = 0.0;
  bool cmd_drive_ = false;
  core::MonoTime last_command_{};
  Counters counters_;
  std::vector<TimedBasePose> history_;  // a ring: history_next_ is the oldest once full
  std::size_t history_next_ = 0;
  bool history_full_ = false;
  std::uint8_t wheels_seq_ = 0, gyro_seq_ = 0, incline_seq_ = 0, sonar_seq_ = 0;
  double wheels_due_ = 0, gyro_due_ = 0, incline_due_ = 0, sonar_due_ = 0;  // seconds
  double elapsed_ = 0;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace yawscan::sim
