// Shadow (mixed-pixel) filter (see header).
#include "yawscan/core/shadow_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace yawscan::core {

std::size_t filter_shadows(std::span<float> ranges, double step_rad,
                           const ShadowFilterConfig& config, std::span<bool> scratch) {
  if (config.min_angle_rad <= 0.0 || config.window < 1) return 0;
  const std::size_t n = std::min(ranges.size(), scratch.size());
  const double tan_min = std::tan(config.min_angle_rad);
  std::fill_n(scratch.begin(), n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const double ri = static_cast<double>(ranges[i]);
    if (!std::isfinite(ri)) continue;
    for (int k = 1; k <= config.window; ++k) {
      for (const int side : {-1, 1}) {
        const auto j = static_cast<std::ptrdiff_t>(i) + side * k;
        if (j < 0 || j >= static_cast<std::ptrdiff_t>(n)) continue;
        const double rj = static_cast<double>(ranges[static_cast<std::size_t>(j)]);
        if (!std::isfinite(rj)) continue;
        // In the plane of the two beams, with point j at range rj on the x axis: point i at
        // (ri cos d, ri sin d). The angle at j between the beam (towards the sensor, -x) and the
        // segment j -> i is atan2(ri sin d, rj - ri cos d); i is shadowed when it is small, i.e.
        // i lies nearly on j's line of sight, in front of j or behind it.
        const double d = step_rad * k;
        const double across = ri * std::sin(d);
        const double along = std::abs(rj - ri * std::cos(d));
        if (across < tan_min * along) scratch[i] = true;
      }
    }
  }
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (scratch[i]) {
      ranges[i] = std::numeric_limits<float>::quiet_NaN();
      ++dropped;
    }
  }
  return dropped;
}

}  // namespace yawscan::core
