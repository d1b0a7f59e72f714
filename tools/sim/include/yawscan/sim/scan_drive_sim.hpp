// The simulated scanDrive: turns as the servo amplifier drives it, publishes its encoder
// frame on the CAN hub at ~1 kHz stamped with its own microsecond clock (configurable offset,
// drift and bus jitter), and fires the index pulse once per revolution. Faults: a missing index
// pulse, a drive restart (clock and sequence back to zero). Keeps the true angle for scoring.
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <mutex>
#include <optional>
#include <random>
#include <thread>

#include "yawscan/core/time.hpp"
#include "yawscan/sim/can_hub.hpp"

namespace yawscan::sim {

struct ScanDriveSimConfig {
  std::uint32_t encoder_id = 0x181;
  int ticks_per_rev = 16384;
  double rate_hz = 1000.0;
  double clock_start_us = 0.0;  // the drive clock's value when the simulation starts
  double drift_ppm = 0.0;       // the drive clock runs fast by this much
  double bus_delay_us = 150.0;  // latch to the end of the frame on the wire (8 bytes, 1 Mbit/s)
  double jitter_us = 0.0;       // extra bus delay per frame, uniform in [0, jitter_us]
  double index_at_deg = 0.0;    // where the index pulse fires (0: at encoder count 0)
  std::uint32_t seed = 1;
};

// What the amplifier makes of the motor now.
struct MotorState {
  double angle_deg = 0.0;  // unwrapped shaft angle
  double speed_deg_s = 0.0;
  bool enabled = false;
  bool fault = false;
};

class ScanDriveSim {
 public:
  using Motor = std::function<MotorState(core::MonoTime)>;
  using IndexEdge = std::function<void(core::MonoTime at, bool rising)>;
  struct Counters {
    std::uint64_t frames = 0;
    std::uint64_t index_pulses = 0;
    std::uint64_t index_suppressed = 0;
    std::uint64_t restarts = 0;
    double angle_deg = 0.0;  // unwrapped true angle
  };

  ScanDriveSim(ScanDriveSimConfig config, CanHub& hub, Motor motor, IndexEdge index);
  ~ScanDriveSim();

  void start();
  void stop();
  void restart();  // the drive reboots: clock and sequence start over
  void set_index_missing(bool missing);
  // The true (unwrapped) drive angle at host time `t`, from the recent history (the last ~4 s).
  std::optional<double> angle_at(core::MonoTime t) const;
  Counters counters() const;

 private:
  void run();
  void tick(core::MonoTime now);

  ScanDriveSimConfig config_;
  CanHub& hub_;
  Motor motor_;
  IndexEdge index_;
  std::mt19937 rng_;
  mutable std::mutex mutex_;  // history_, counters_ and the fault switches vs. accessors
  struct Sample {
    core::MonoTime t;
    double angle_deg;
  };
  std::array<Sample, 4096> history_{};
  std::size_t history_count_ = 0;
  std::size_t history_head_ = 0;
  Counters counters_;
  bool index_missing_ = false;
  bool restart_pending_ = false;
  core::MonoTime clock_zero_{};  // host time at which the drive clock read clock_start
  double clock_start_us_ = 0.0;
  std::uint8_t seq_ = 0;
  core::MonoTime last_t_{};
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace yawscan::sim
