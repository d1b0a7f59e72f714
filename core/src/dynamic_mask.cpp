#include "yawscan/core/dynamic_mask.hpp"

#include <algorithm>
#include <cmath>

namespace yawscan::core {

DynamicMaskStats mask_dynamic(const Cloud& cloud, const DynamicMaskConfig& config,
                              std::vector<std::int32_t>& grid, std::vector<std::uint8_t>& masked) {
  DynamicMaskStats stats;
  masked.assign(cloud.size(), 0);
  if (config.max_width_lines <= 0 || cloud.empty()) return stats;
  std::uint64_t max_line = 0, max_beam = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    max_line = std::max<std::uint64_t>(max_line, cloud.line[i]);
    max_beam = std::max<std::uint64_t>(max_beam, cloud.beam[i]);
  }
  // Line numbers from a file can be anything: a grid far larger than the cloud is no scan.
  if ((max_line + 1) * (max_beam + 1) > 4 * std::uint64_t(cloud.size()) + (1u << 20)) return stats;
  const std::uint32_t lines = std::uint32_t(max_line + 1), beams = std::uint32_t(max_beam + 1);
  grid.assign(std::size_t(lines) * beams, -1);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    grid[std::size_t(cloud.line[i]) * beams + cloud.beam[i]] = std::int32_t(i);

  const int n_lines = int(lines), width = std::min(config.max_width_lines, n_lines);
  auto at = [&](int l, std::uint32_t b) -> std::int32_t {
    if (config.wrap) {
      l = ((l % n_lines) + n_lines) % n_lines;
    } else if (l < 0 || l >= n_lines) {
      return -1;
    }
    return grid[std::size_t(l) * beams + b];
  };
  auto agree = [&](std::int32_t a, std::int32_t b) {
    const float ra = cloud.range_m[std::size_t(a)], rb = cloud.range_m[std::size_t(b)];
    const double tol =
        std::max(config.range_tolerance_m, config.range_tolerance_rel * double(std::max(ra, rb)));
    return std::abs(double(ra) - double(rb)) <= tol;
  };
  auto differs = [&](std::int32_t p, std::int32_t background) {
    if (agree(p, background)) return false;
    if (config.intensity_step <= 0.0) return true;
    return std::abs(double(cloud.intensity[std::size_t(p)]) -
                    double(cloud.intensity[std::size_t(background)])) >= config.intensity_step;
  };
  const int last_start = config.wrap ? n_lines : n_lines - 1;
  for (std::uint32_t b = 0; b < beams; ++b) {
    for (int s = config.wrap ? 0 : 1; s < last_start; ++s) {
      const std::int32_t before = at(s - 1, b);
      const std::int32_t first = at(s, b);
      if (before < 0 || first < 0 || !differs(first, before)) continue;
      // The run s..e: every point differs from `before`; the line after agrees with it again.
      for (int e = s; e < s + width && e + 1 < s - 1 + n_lines; ++e) {
        const std::int32_t p = at(e, b);
        if (p < 0 || !differs(p, before)) break;
        const std::int32_t after = at(e + 1, b);
        if (after < 0) break;
        if (agree(after, before)) {
          for (int k = s; k <= e; ++k) {
            std::uint8_t& m = masked[std::size_t(at(k, b))];
            stats.masked += m == 0;
            m = 1;
          }
          ++stats.runs;
          break;
        }
      }
    }
  }
  return stats;
}

Cloud without_masked(const Cloud& cloud, const std::vector<std::uint8_t>& masked) {
  Cloud out;
  out.index = cloud.index;
  out.pattern = cloud.pattern;
  out.mount = cloud.mount;
  out.origin = cloud.origin;
  out.track = cloud.track;
  out.start = cloud.start;
  out.end = cloud.end;
  out.dropped = cloud.dropped;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (i >= masked.size() || !masked[i]) out.push(cloud.point(i));
  return out;
}

}  // namespace yawscan::core
