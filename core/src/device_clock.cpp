// DeviceClock (see header and docs/drive-timing.md).
#include "yawscan/core/device_clock.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace yawscan::core {

DeviceClock::DeviceClock(DeviceClockConfig config) : config_(config) {
  const std::size_t window = std::max<std::size_t>(config_.window, 2);
  config_.bins = std::clamp<std::size_t>(config_.bins, 2, window);
  bin_size_ = std::max<std::size_t>(window / config_.bins, 1);
  minima_.resize(config_.bins);
  fit_points_.resize(config_.bins + 1);
  pending_.resize(std::max<std::size_t>(config_.restart_confirm, 1));
  reset();
}

void DeviceClock::reset() {
  started_ = false;
  slope_ = 1;
  phase_ = 0;
  samples_ = 0;
  pending_count_ = 0;
  minima_count_ = head_ = bin_fill_ = 0;
}

DeviceTime DeviceClock::update(std::uint32_t device_us, MonoTime received) {
  if (!started_) {
    start(device_us, received);
    return report(Point{});
  }
  // Unwrap: consecutive samples are much less than half the counter's range (35.8 min) apart.
  const std::int64_t step_us = static_cast<std::int32_t>(device_us - last_raw_);
  const std::int64_t unwrapped = device_us_ + step_us;
  const Point p{(unwrapped - origin_us_) * 1000, (received - origin_host_).count()};
  const double r = residual(p);
  const double jump = static_cast<double>(config_.reset_jump.count());
  // Backwards, or received before it was sent: nothing but a new device epoch explains that.
  if (static_cast<double>(step_us) * 1000.0 < -jump || r < -jump)
    return restart(device_us, received);
  last_raw_ = device_us;
  device_us_ = unwrapped;
  if (r > jump) {
    // Behind the host by a jump: a restart (the counter began again, and its new value happens
    // to read as forward) or a long reception delay. Only a run of them is a restart.
    pending_[pending_count_++] = Raw{device_us, received};
    if (pending_count_ >= pending_.size()) {
      const std::size_t n = pending_count_;
      ++restarts_;
      start(pending_[0].device_us, pending_[0].received);
      Point last{};
      for (std::size_t i = 1; i < n; ++i)
        last = advance(pending_[i].device_us, pending_[i].received);
      DeviceTime out = report(last);
      out.restarted = true;
      return out;
    }
    accept(p);
    DeviceTime out = report(p);
    out.jump_pending = true;
    return out;
  }
  pending_count_ = 0;
  accept(p);
  return report(p);
}

MonoTime DeviceClock::to_host(std::uint32_t device_us) const {
  if (!started_) return MonoTime{};
  const std::int64_t unwrapped = device_us_ + static_cast<std::int32_t>(device_us - last_raw_);
  const double fit =
      fit_at((unwrapped - origin_us_) * 1000) - static_cast<double>(config_.min_delay.count());
  return origin_host_ + Nanos{std::llround(fit)};
}

void DeviceClock::start(std::uint32_t device_us, MonoTime received) {
  // The drift learnt before a restart stays as the first guess: the drive's oscillator is the
  // same one.
  started_ = true;
  last_raw_ = device_us;
  device_us_ = origin_us_ = device_us;
  origin_host_ = received;
  samples_ = 0;
  pending_count_ = 0;
  minima_count_ = head_ = bin_fill_ = 0;
  phase_ = 0;
  accept(Point{});
}

DeviceClock::Point DeviceClock::advance(std::uint32_t device_us, MonoTime received) {
  device_us_ += static_cast<std::int32_t>(device_us - last_raw_);
  last_raw_ = device_us;
  const Point p{(device_us_ - origin_us_) * 1000, (received - origin_host_).count()};
  accept(p);
  return p;
}

DeviceTime DeviceClock::restart(std::uint32_t device_us, MonoTime received) {
  ++restarts_;
  start(device_us, received);
  DeviceTime out = report(Point{});
  out.restarted = true;
  return out;
}

void DeviceClock::accept(Point p) {
  // The bin's minimum by residual against the current line, so that drift does not decide it.
  if (bin_fill_ == 0 || residual(p) < residual(bin_min_)) bin_min_ = p;
  ++samples_;
  if (++bin_fill_ >= bin_size_) {
    if (minima_count_ < minima_.size()) {
      minima_[(head_ + minima_count_++) % minima_.size()] = bin_min_;
    } else {
      minima_[head_] = bin_min_;
      head_ = (head_ + 1) % minima_.size();
    }
    bin_fill_ = 0;
  }
  refit();
}

void DeviceClock::refit() {
  std::size_t n = 0;
  for (std::size_t i = 0; i < minima_count_; ++i)
    fit_points_[n++] = minima_[(head_ + i) % minima_.size()];
  if (bin_fill_ > 0) fit_points_[n++] = bin_min_;
  if (n == 0) return;
  const Point ref = fit_points_[0];  // fit relative to the oldest point: small numbers
  auto dx = [&](std::size_t k) { return static_cast<double>(fit_points_[k].x - ref.x); };
  auto dy = [&](std::size_t k) { return static_cast<double>(fit_points_[k].y - ref.y); };
  // Least squares over the points within `tolerance` of the lowest against `slope`; NaN when
  // they are too few or span too little.
  auto fit_slope = [&](double slope, double tolerance) {
    double lowest = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < n; ++k) lowest = std::min(lowest, dy(k) - slope * dx(k));
    double sx = 0, sy = 0, sxx = 0, sxy = 0, x_min = 0, x_max = 0;
    std::size_t used = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (dy(k) - slope * dx(k) > lowest + tolerance) continue;
      const double x = dx(k), y = dy(k);
      x_min = used == 0 ? x : std::min(x_min, x);
      x_max = used == 0 ? x : std::max(x_max, x);
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
      ++used;
    }
    const double u = static_cast<double>(used);
    const double denom = u * sxx - sx * sx;
    if (used < 2 || denom <= 0 || x_max - x_min < static_cast<double>(config_.min_fit_span.count()))
      return std::numeric_limits<double>::quiet_NaN();
    return (u * sxy - sx * sy) / denom;
  };
  // First over every bin minimum, then again without those well above the envelope that first
  // line shows (a bin that a stall delayed throughout).
  const double all = fit_slope(slope_, std::numeric_limits<double>::infinity());
  if (!std::isnan(all)) {
    const double kept = fit_slope(all, static_cast<double>(config_.envelope_tolerance.count()));
    if (!std::isnan(kept)) {
      const double limit = config_.max_drift_ppm * 1e-6;
      slope_ = 1.0 + std::clamp(kept - 1.0, -limit, limit);
    }
  }
  // Phase: the line with this slope through the window's least-delayed point.
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < n; ++k) lowest = std::min(lowest, dy(k) - slope_ * dx(k));
  phase_ = static_cast<double>(ref.y) + lowest - slope_ * static_cast<double>(ref.x);
}

double DeviceClock::fit_at(std::int64_t x) const {
  return phase_ + slope_ * static_cast<double>(x);
}

double DeviceClock::residual(Point p) const { return static_cast<double>(p.y) - fit_at(p.x); }

DeviceTime DeviceClock::report(Point p) const {
  DeviceTime out;
  const double fit = fit_at(p.x) - static_cast<double>(config_.min_delay.count());
  out.time = origin_host_ + Nanos{std::llround(fit)};
  out.delay = (origin_host_ + Nanos{p.y}) - out.time;
  out.device_us = origin_us_ + p.x / 1000;
  out.offset = out.time.time_since_epoch() - Nanos{out.device_us * 1000};
  out.drift_ppm = (1.0 / slope_ - 1.0) * 1e6;
  out.locked = samples_ >= config_.lock_samples && pending_count_ == 0;
  return out;
}

}  // namespace yawscan::core
