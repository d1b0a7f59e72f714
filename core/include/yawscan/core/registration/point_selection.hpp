// Point selection without performance reduction (paper 000 §3.1). A turning scanner measures
// every line through the same two poles (the ends of its turning axis), so the point density
// grows towards them as 1 / cos(elevation), the elevation measured from the plane normal to the
// axis. Keeping each point with probability cos(elevation) / n_sd makes the density uniform over
// the sphere; with n_sd = 1 about 2/pi = 0.64 of the points stay (the paper's
// "0.64 x N_total / n_sd"). Deterministic: error diffusion in the points' order, no random
// numbers, so the same cloud always yields the same selection. Pure; `out` keeps its capacity.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "yawscan/core/registration/points_view.hpp"

namespace yawscan::core::registration {

struct PointSelectionConfig {
  double sampling_ratio = 1.0;  // n_sd >= 1: keep 1 / n_sd of the uniform-density points
  double min_range_m = 0.1;     // points nearer the scanner than this are not used
  double max_range_m = 80.0;    // nor farther (the LMS 291's 8 m/80 m modes; 3DTK's 32.7 m)
  // > 0: then at most one point per cube of this edge (the first in order), which evens out the
  // 1 / r^2 density of range scans as slam6D's octree reduction does; 0: off.
  double voxel_m = 0.0;
};

struct PointSelectionStats {
  std::size_t total = 0;
  std::size_t kept = 0;
  // kept / total: ~0.64 / n_sd for a full sphere; the paper's "points reduction ratio".
  double kept_fraction() const { return total ? double(kept) / double(total) : 0.0; }
};

// Indices into `points` of the selected points, in order. `origin` is the scanner's centre and
// `axis` its turning axis (unit), both in the points' frame.
PointSelectionStats select_points(const PointsView& points, const Eigen::Vector3f& origin,
                                  const Eigen::Vector3f& axis, const PointSelectionConfig& config,
                                  std::vector<std::uint32_t>& out);

// Keeps, in place, the first of `indices` in each cube of edge `voxel_m` (> 0); NaN points go,
// points more than 1e6 cubes from the origin stay unthinned.
void thin_by_voxel(const PointsView& points, float voxel_m, std::vector<std::uint32_t>& indices);

}  // namespace yawscan::core::registration
