// ScanClock (see header).
#include "yawscan/core/scan_clock.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace yawscan::core {

ScanClock::ScanClock(ScanClockConfig config)
    : config_(config), revs_(std::max<std::size_t>(config.window, 2)), raws_(revs_.size()) {
  config_.bins = std::clamp<std::size_t>(config_.bins, 2, revs_.size());
  reset();
}

void ScanClock::reset() {
  count_ = head_ = 0;
  late_streak_ = 0;
  started_ = false;
  period_ns_ = static_cast<double>(config_.nominal_period.count());
  phase_ns_ = 0;
}

ScanTime ScanClock::update(MonoTime raw) {
  ScanTime out;
  if (!started_) {
    origin_ = raw;
    started_ = true;
    out.restarted = true;
  }
  const double t = static_cast<double>((raw - origin_).count());
  std::int64_t rev = 0;
  if (count_ > 0) {
    // Delays are never negative, so floor, not round: any delay shorter than a period minus the
    // margin lands on the right revolution (the margin absorbs a slightly early envelope).
    rev = static_cast<std::int64_t>(std::floor(
        (t - phase_ns_ + static_cast<double>(config_.early_margin.count())) / period_ns_));
    const std::size_t last = (head_ + revs_.size() - 1) % revs_.size();
    if (rev <= revs_[last]) rev = revs_[last] + 1;  // one telegram per revolution at most
    const double residual = t - (phase_ns_ + static_cast<double>(rev) * period_ns_);
    // Every telegram late by more than the threshold, many in a row: not jitter but a new
    // phase (the sensor restarted) or a new constant delay. Start again from here.
    late_streak_ =
        residual > static_cast<double>(config_.relock_threshold.count()) ? late_streak_ + 1 : 0;
    if (late_streak_ >= config_.relock_after) {
      reset();
      ScanTime again = update(raw);
      again.restarted = true;
      return again;
    }
  }
  revs_[head_] = rev;
  raws_[head_] = static_cast<std::int64_t>(t);
  head_ = (head_ + 1) % revs_.size();
  count_ = std::min(count_ + 1, revs_.size());
  refit();
  const double fit = phase_ns_ + static_cast<double>(rev) * period_ns_;
  out.sweep_end = origin_ + Nanos{static_cast<std::int64_t>(std::llround(fit))};
  out.revolution = rev;
  out.period = Nanos{static_cast<std::int64_t>(std::llround(period_ns_))};
  out.raw_minus_fit = Nanos{static_cast<std::int64_t>(std::llround(t - fit))};
  return out;
}

void ScanClock::refit() {
  // Oldest entry first.
  const std::size_t n = count_;
  const std::size_t first = (head_ + revs_.size() - n) % revs_.size();
  const std::size_t bins = std::min(config_.bins, n);
  // One lower-envelope point per bin: the sample with the smallest residual against the
  // current line (so a steep period error cannot bias which sample is the minimum).
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::size_t points = 0;
  for (std::size_t b = 0; b < bins; ++b) {
    const std::size_t lo = b * n / bins, hi = (b + 1) * n / bins;
    double best_residual = std::numeric_limits<double>::infinity();
    double bx = 0, by = 0;
    for (std::size_t i = lo; i < hi; ++i) {
      const std::size_t k = (first + i) % revs_.size();
      const double x = static_cast<double>(revs_[k]);
      const double y = static_cast<double>(raws_[k]);
      const double r = y - (phase_ns_ + x * period_ns_);
      if (r < best_residual) {
        best_residual = r;
        bx = x;
        by = y;
      }
    }
    if (!std::isfinite(best_residual)) continue;
    sx += bx;
    sy += by;
    sxx += bx * bx;
    sxy += bx * by;
    ++points;
  }
  const double np = static_cast<double>(points);
  const double denom = np * sxx - sx * sx;
  const double span =
      n > 1 ? static_cast<double>(revs_[(head_ + revs_.size() - 1) % revs_.size()] - revs_[first])
            : 0;
  if (points >= 2 && denom > 0 && span >= 64) {
    // Enough revolutions for a slope better than the nominal period.
    const double slope = (np * sxy - sx * sy) / denom;
    const double nominal = static_cast<double>(config_.nominal_period.count());
    if (std::abs(slope - nominal) < nominal * 1e-3) period_ns_ = slope;  // within 1000 ppm
  }
  // Phase: the line with this period through the lowest point of the window.
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = (first + i) % revs_.size();
    lowest = std::min(lowest,
                      static_cast<double>(raws_[k]) - static_cast<double>(revs_[k]) * period_ns_);
  }
  phase_ns_ = lowest;
}

Nanos beam_offset(double angle_deg, int revolution, int revolutions, Nanos period) {
  const double p = static_cast<double>(period.count());
  const double before_end =
      static_cast<double>(revolutions - 1 - revolution) * p + (180.0 - angle_deg) / 360.0 * p;
  return Nanos{-static_cast<std::int64_t>(std::llround(before_end))};
}

}  // namespace yawscan::core
