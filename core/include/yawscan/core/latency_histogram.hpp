// Wake-up/latency statistics with a fixed bin array: record() never allocates, so hard-timed
// loops can use it; min/avg/max are exact, percentiles have the bin width's resolution.
#pragma once

#include <cstdint>
#include <vector>

#include "yawscan/core/time.hpp"

namespace yawscan::core {

struct LatencySummary {
  std::uint64_t count = 0;
  Nanos min{0};
  Nanos avg{0};
  Nanos max{0};
  Nanos p50{0};
  Nanos p99{0};
  Nanos p999{0};
  std::uint64_t overflow = 0;  // samples beyond the binned range (still in min/avg/max)
};

class LatencyHistogram {
 public:
  // Bins of `bin_width` covering [0, bin_width * bins); allocated here, once.
  explicit LatencyHistogram(Nanos bin_width = Nanos{1000}, std::size_t bins = 20000);

  void record(Nanos latency);  // negative latencies count as zero
  void reset();
  LatencySummary summary() const;

 private:
  Nanos percentile(double fraction) const;

  Nanos bin_width_;
  std::vector<std::uint64_t> bins_;
  std::uint64_t count_ = 0;
  std::uint64_t overflow_ = 0;
  std::int64_t sum_ns_ = 0;
  Nanos min_{0};
  Nanos max_{0};
};

}  // namespace yawscan::core
