// DriveTracker (see header).
#include "yawscan/daemon/drive_tracker.hpp"

#include <cmath>
#include <numbers>

namespace yawscan::daemon {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kDeg = 180.0 / std::numbers::pi;

double wrap_pi(double a) { return a - kTwoPi * std::floor((a + std::numbers::pi) / kTwoPi); }

core::DeviceClockConfig clock_config(const config::ScanDriveConfig& c) {
  core::DeviceClockConfig k;
  k.window = static_cast<std::size_t>(c.clock_window);
  k.bins = std::min<std::size_t>(16, k.window / 2);
  k.reset_jump = std::chrono::milliseconds(c.clock_reset_ms);
  k.lock_samples = std::min<std::size_t>(k.lock_samples, k.window / 2);
  k.min_delay = std::chrono::microseconds(c.clock_min_delay_us);
  return k;
}

}  // namespace

DriveTracker::DriveTracker(const config::ScanDriveConfig& config)
    : config_(config), clock_(clock_config(config)) {}

std::size_t DriveTracker::step(core::MonoTime now, SpscRing<DriveSample>* drive,
                               SpscRing<IndexEdge>* index, RtLog& log, SessionTap* tap) {
  std::size_t popped = 0;
  DriveSample s;
  while (drive != nullptr && drive->try_pop(s)) {
    if (tap != nullptr) tap->drive(s);
    add(s, log);
    ++popped;
  }
  IndexEdge e;
  while (index != nullptr && index->try_pop(e)) {
    if (tap != nullptr) tap->index(e);
    ++popped;
    stats_.index_edges.fetch_add(1, std::memory_order_relaxed);
    if (pending_count_ == pending_.size()) {
      stats_.index_unchecked.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    pending_[pending_count_++] = e;
  }
  // Edges are checked once a sample newer than them has arrived.
  std::size_t kept = 0;
  const core::MonoTime newest = history_.empty() ? core::MonoTime{} : history_.newest().time;
  for (std::size_t i = 0; i < pending_count_; ++i) {
    if (!history_.empty() && pending_[i].time <= newest) {
      check_index(pending_[i], log);
    } else if (now - pending_[i].time > std::chrono::seconds(1)) {
      stats_.index_unchecked.fetch_add(1, std::memory_order_relaxed);  // no drive samples
    } else {
      pending_[kept++] = pending_[i];
    }
  }
  pending_count_ = kept;
  check_missing_index(now, log);
  return popped;
}

void DriveTracker::add(const DriveSample& s, RtLog& log) {
  const core::DeviceTime t = clock_.update(s.drive_us, s.received);
  if (t.restarted) {
    stats_.clock_restarts.fetch_add(1, std::memory_order_relaxed);
    log.log(s.received, config::LogLevel::kWarn,
            "scanDrive clock restarted (drive rebooted?): clock alignment starts over");
    history_.clear();  // times before and after the restart do not interpolate
    pending_count_ = 0;
  }
  if (have_angle_) {
    unwrapped_rad_ += wrap_pi(s.angle_rad - last_raw_rad_);
  } else {
    unwrapped_rad_ = s.angle_rad;
    have_angle_ = true;
  }
  last_raw_rad_ = s.angle_rad;
  // A sample that may be the first of a drive restart is timed on the old fit: kept out of the
  // history until the clock has decided.
  if (t.jump_pending) return;
  // A sample not after the previous cannot interpolate: skipped.
  if (!history_.add(t.time, unwrapped_rad_)) return;

  stats_.samples.fetch_add(1, std::memory_order_relaxed);
  stats_.locked.store(t.locked, std::memory_order_relaxed);
  stats_.drift_ppm.store(t.drift_ppm, std::memory_order_relaxed);
  stats_.offset_ns.store(t.offset.count(), std::memory_order_relaxed);
  stats_.last_delay_ns.store(t.delay.count(), std::memory_order_relaxed);
  if (t.locked && t.delay.count() > stats_.max_delay_ns.load(std::memory_order_relaxed)) {
    stats_.max_delay_ns.store(t.delay.count(), std::memory_order_relaxed);
  }
  stats_.last_time_ns.store(core::to_ns(t.time), std::memory_order_relaxed);
  stats_.last_angle_rad.store(unwrapped_rad_, std::memory_order_relaxed);
  if (history_.size() >= 100) {  // speed over the last ~0.1 s
    const core::AngleSample& old = history_.get(history_.size() - 100);
    const double dt = core::to_seconds(t.time - old.time);
    if (dt > 0)
      stats_.speed_rad_s.store((unwrapped_rad_ - old.angle_rad) / dt, std::memory_order_relaxed);
  }
}

void DriveTracker::check_index(const IndexEdge& e, RtLog& log) {
  const auto angle = angle_at(e.time);
  if (!angle) {
    stats_.index_unchecked.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  // The index marks encoder count 0, whose drive angle is the configured zero offset.
  const double error = wrap_pi(*angle - config_.zero_offset_deg / kDeg);
  stats_.index_checked.fetch_add(1, std::memory_order_relaxed);
  stats_.index_last_error_rad.store(error, std::memory_order_relaxed);
  if (std::abs(error) > stats_.index_max_error_rad.load(std::memory_order_relaxed)) {
    stats_.index_max_error_rad.store(std::abs(error), std::memory_order_relaxed);
  }
  if (std::abs(error) * kDeg > config_.index_tolerance_deg) {
    stats_.index_mismatches.fetch_add(1, std::memory_order_relaxed);
    log.log(e.time, config::LogLevel::kWarn,
            "index pulse {:.2f} deg away from the encoder zero (tolerance {:.2f} deg)",
            error * kDeg, config_.index_tolerance_deg);
  }
  index_seen_ = true;
  last_index_rad_ = *angle;
}

void DriveTracker::check_missing_index(core::MonoTime now, RtLog& log) {
  if (!index_seen_ || !have_angle_) return;
  // A revolution and a half without a pulse: one is missing; expect the next a turn further on.
  const double since = unwrapped_rad_ - last_index_rad_;
  if (std::abs(since) < 1.5 * kTwoPi) return;
  stats_.index_missing.fetch_add(1, std::memory_order_relaxed);
  last_index_rad_ += std::copysign(kTwoPi, since);
  log.log(now, config::LogLevel::kWarn,
          "index pulse missing: the drive turned {:.0f} deg without one", std::abs(since) * kDeg);
}

nlohmann::json DriveTracker::status(core::MonoTime now) const {
  const auto samples = stats_.samples.load();
  const double angle = stats_.last_angle_rad.load();
  const double wrapped = angle - kTwoPi * std::floor(angle / kTwoPi);
  const std::int64_t t = stats_.last_time_ns.load();
  return {
      {"samples", samples},
      {"clock",
       {{"locked", stats_.locked.load()},
        {"drift_ppm", stats_.drift_ppm.load()},
        {"offset_s", static_cast<double>(stats_.offset_ns.load()) * 1e-9},
        {"last_delay_us", static_cast<double>(stats_.last_delay_ns.load()) * 1e-3},
        {"max_delay_us", static_cast<double>(stats_.max_delay_ns.load()) * 1e-3},
        {"restarts", stats_.clock_restarts.load()}}},
      {"angle_deg", wrapped * kDeg},
      {"revolutions", angle / kTwoPi},
      {"speed_deg_s", stats_.speed_rad_s.load() * kDeg},
      {"time_ns", t},  // aligned time of angle_deg (CLOCK_MONOTONIC)
      {"age_s", samples == 0 ? nlohmann::json(nullptr)
                             : nlohmann::json(core::to_seconds(now - core::mono_from_ns(t)))},
      {"index",
       {{"edges", stats_.index_edges.load()},
        {"checked", stats_.index_checked.load()},
        {"unchecked", stats_.index_unchecked.load()},
        {"mismatches", stats_.index_mismatches.load()},
        {"missing", stats_.index_missing.load()},
        {"last_error_deg", stats_.index_last_error_rad.load() * kDeg},
        {"max_error_deg", stats_.index_max_error_rad.load() * kDeg}}},
  };
}

}  // namespace yawscan::daemon
