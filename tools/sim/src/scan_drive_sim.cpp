// ScanDriveSim (see header).
#include "yawscan/sim/scan_drive_sim.hpp"

#include <cmath>

#include "yawscan/drivers/can/scan_drive_frames.hpp"
#include "yawscan/sim/sim_clock.hpp"

namespace yawscan::sim {

namespace can = drivers::can;

ScanDriveSim::ScanDriveSim(ScanDriveSimConfig config, CanHub& hub, Motor motor, IndexEdge index)
    : config_(config),
      hub_(hub),
      motor_(std::move(motor)),
      index_(std::move(index)),
      rng_(config.seed),
      clock_start_us_(config.clock_start_us) {}

ScanDriveSim::~ScanDriveSim() { stop(); }

void ScanDriveSim::start() {
  if (running_.exchange(true)) return;
  clock_zero_ = sim_now();
  last_t_ = clock_zero_;
  thread_ = std::thread([this] { run(); });
}

void ScanDriveSim::stop() {
  if (running_.exchange(false) && thread_.joinable()) thread_.join();
}

void ScanDriveSim::restart() {
  std::lock_guard lock(mutex_);
  restart_pending_ = true;
}

void ScanDriveSim::set_index_missing(bool missing) {
  std::lock_guard lock(mutex_);
  index_missing_ = missing;
}

void ScanDriveSim::run() {
  const auto period = core::Nanos(static_cast<std::int64_t>(1e9 / config_.rate_hz));
  core::MonoTime next = sim_now() + period;
  while (running_.load(std::memory_order_acquire)) {
    sleep_until(next);
    const core::MonoTime now = sim_now();
    tick(now);
    next += period;
    if (next < now) next = now + period;  // fell behind (a loaded host): resume on time
  }
}

void ScanDriveSim::tick(core::MonoTime now) {
  const MotorState motor = motor_ ? motor_(now) : MotorState{};
  double from = 0.0, to = 0.0;
  bool suppress = false;
  core::MonoTime previous{};
  can::EncoderFrame frame;
  {
    std::lock_guard lock(mutex_);
    if (restart_pending_) {
      restart_pending_ = false;
      clock_zero_ = now;
      clock_start_us_ = 0.0;
      seq_ = 0;
      ++counters_.restarts;
    }
    previous = last_t_;
    last_t_ = now;
    from = counters_.frames == 0 ? motor.angle_deg : counters_.angle_deg;
    to = motor.angle_deg;
    history_[history_head_] = {now, to};
    history_head_ = (history_head_ + 1) % history_.size();
    history_count_ = std::min(history_count_ + 1, history_.size());
    counters_.angle_deg = to;
    suppress = index_missing_;

    const double rev = static_cast<double>(config_.ticks_per_rev);
    const double turns = to / 360.0;
    const double ticks = std::floor((turns - std::floor(turns)) * rev);
    frame.count = static_cast<std::uint16_t>(std::min(ticks, rev - 1.0));
    const double us = clock_start_us_ +
                      core::to_seconds(now - clock_zero_) * 1e6 * (1.0 + config_.drift_ppm * 1e-6);
    frame.drive_us =
        static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::floor(us)) & 0xFFFFFFFFu);
    frame.seq = seq_++;
    frame.status = can::EncoderFrame::kEncoderOk;
    if (motor.enabled) frame.status |= can::EncoderFrame::kEnabled;
    if (motor.fault) frame.status |= can::EncoderFrame::kFault;
    if (clock_start_us_ == 0.0 && us < 1e6) frame.status |= can::EncoderFrame::kBooted;
    ++counters_.frames;
  }

  // The index pulse at each crossing of index_at_deg (either direction), timed within the tick.
  const double k_from = std::floor((from - config_.index_at_deg) / 360.0);
  const double k_to = std::floor((to - config_.index_at_deg) / 360.0);
  if (k_from != k_to && index_) {
    const double crossing = config_.index_at_deg + 360.0 * std::max(k_from, k_to);
    const double f = (crossing - from) / (to - from);
    const core::Nanos span = now - previous;
    const core::MonoTime at =
        previous + core::Nanos(static_cast<std::int64_t>(f * static_cast<double>(span.count())));
    if (suppress) {
      std::lock_guard lock(mutex_);
      ++counters_.index_suppressed;
    } else {
      index_(at, true);
      index_(at + std::chrono::microseconds(200), false);
      std::lock_guard lock(mutex_);
      ++counters_.index_pulses;
    }
  }

  // The frame is on the wire after the drive's latch-to-transmit time and a random bus delay.
  double delay_ns = config_.bus_delay_us * 1e3;
  if (config_.jitter_us > 0.0) {
    delay_ns += std::uniform_real_distribution<double>(0.0, config_.jitter_us * 1e3)(rng_);
  }
  sleep_until(now + core::Nanos(static_cast<std::int64_t>(delay_ns)));
  hub_.send(can::encode(frame, config_.encoder_id));
}

std::optional<double> ScanDriveSim::angle_at(core::MonoTime t) const {
  std::lock_guard lock(mutex_);
  if (history_count_ < 2) return std::nullopt;
  const std::size_t n = history_.size();
  const std::size_t oldest = (history_head_ + n - history_count_) % n;
  const auto at = [&](std::size_t k) -> const Sample& { return history_[(oldest + k) % n]; };
  if (t < at(0).t || t > at(history_count_ - 1).t) return std::nullopt;
  std::size_t lo = 0, hi = history_count_ - 1;  // the first sample at or after t
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (at(mid).t < t) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  const Sample& b = at(lo);
  if (lo == 0 || b.t == t) return b.angle_deg;
  const Sample& a = at(lo - 1);
  const double f =
      static_cast<double>((t - a.t).count()) / static_cast<double>((b.t - a.t).count());
  return a.angle_deg + f * (b.angle_deg - a.angle_deg);
}

ScanDriveSim::Counters ScanDriveSim::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

}  // namespace yawscan::sim
