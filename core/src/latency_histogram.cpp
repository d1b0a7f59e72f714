// Fixed-bin latency histogram (see header).
#include "yawscan/core/latency_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace yawscan::core {

LatencyHistogram::LatencyHistogram(Nanos bin_width, std::size_t bins)
    : bin_width_(bin_width.count() > 0 ? bin_width : Nanos{1}),
      bins_(std::max<std::size_t>(bins, 1), 0) {}

void LatencyHistogram::record(Nanos latency) {
  if (latency.count() < 0) latency = Nanos{0};
  if (count_ == 0 || latency < min_) min_ = latency;
  if (count_ == 0 || latency > max_) max_ = latency;
  ++count_;
  sum_ns_ += latency.count();
  const auto index = static_cast<std::uint64_t>(latency.count() / bin_width_.count());
  if (index < bins_.size()) {
    ++bins_[index];
  } else {
    ++overflow_;
  }
}

void LatencyHistogram::reset() {
  std::fill(bins_.begin(), bins_.end(), 0);
  count_ = overflow_ = 0;
  sum_ns_ = 0;
  min_ = max_ = Nanos{0};
}

Nanos LatencyHistogram::percentile(double fraction) const {
  if (count_ == 0) return Nanos{0};
  const auto rank = static_cast<std::uint64_t>(std::ceil(fraction * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (seen >= rank) {
      // The upper edge of the bin, clamped to the exact extremes.
      const Nanos edge{static_cast<std::int64_t>(i + 1) * bin_width_.count()};
      return std::clamp(edge, min_, max_);
    }
  }
  return max_;  // the rank falls among the overflow samples
}

LatencySummary LatencyHistogram::summary() const {
  LatencySummary s;
  s.count = count_;
  s.overflow = overflow_;
  if (count_ == 0) return s;
  s.min = min_;
  s.max = max_;
  s.avg = Nanos{sum_ns_ / static_cast<std::int64_t>(count_)};
  s.p50 = percentile(0.50);
  s.p99 = percentile(0.99);
  s.p999 = percentile(0.999);
  return s;
}

}  // namespace yawscan::core
