#include "yawscan/core/registration/point_selection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_set>

namespace yawscan::core::registration {

PointSelectionStats select_points(const PointsView& points, const Eigen::Vector3f& origin,
                                  const Eigen::Vector3f& axis, const PointSelectionConfig& config,
                                  std::vector<std::uint32_t>& out) {
  out.clear();
  PointSelectionStats stats;
  stats.total = points.size;
  const double keep_scale = 1.0 / std::max(1.0, config.sampling_ratio);
  const float min_sq = float(config.min_range_m * config.min_range_m);
  const float max_sq = float(config.max_range_m * config.max_range_m);
  double carry = 0.0;  // error diffusion: the fraction of a point owed so far
  for (std::size_t i = 0; i < points.size; ++i) {
    const Eigen::Vector3f d = points.at(i) - origin;
    const float sq = d.squaredNorm();
    if (!(sq >= min_sq && sq <= max_sq)) continue;  // also drops NaN
    const float s = d.dot(axis) / std::sqrt(sq);    // sin(elevation)
    carry += double(std::sqrt(std::max(0.0f, 1.0f - s * s))) * keep_scale;
    if (carry >= 1.0) {
      carry -= 1.0;
      out.push_back(std::uint32_t(i));
    }
  }
  if (config.voxel_m > 0.0) thin_by_voxel(points, float(config.voxel_m), out);
  stats.kept = out.size();
  return stats;
}

void thin_by_voxel(const PointsView& points, float voxel_m, std::vector<std::uint32_t>& indices) {
  std::unordered_set<std::uint64_t> seen;
  seen.reserve(indices.size());
  const float inv = 1.0f / voxel_m;
  std::size_t kept = 0;
  for (const std::uint32_t i : indices) {
    const Eigen::Vector3f p = points.at(i) * inv;
    if (!p.allFinite()) continue;
    if (p.cwiseAbs().maxCoeff() > 1e6f) {  // beyond the packed keys' range: kept, unthinned
      indices[kept++] = i;
      continue;
    }
    // 21 bits per axis: +-1e6 cells.
    auto cell = [](float v) {
      return std::uint64_t(std::int64_t(std::floor(v)) + (1 << 20)) & 0x1FFFFF;
    };
    const std::uint64_t key = cell(p.x()) | cell(p.y()) << 21 | cell(p.z()) << 42;
    if (seen.insert(key).second) indices[kept++] = i;
  }
  indices.resize(kept);
}

}  // namespace yawscan::core::registration
