// A read-only view of a cloud's point positions (and intensities) for the registration code:
// three float arrays and an optional fourth, no copy. A Cloud has two sets (world and sensor
// frame); any structure-of-arrays source works.
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "yawscan/core/cloud.hpp"

namespace yawscan::core::registration {

struct PointsView {
  const float* x = nullptr;
  const float* y = nullptr;
  const float* z = nullptr;
  const float* intensity = nullptr;  // nullptr: the source has none (3DTK "uos", PCD xyz)
  std::size_t size = 0;

  Eigen::Vector3f at(std::size_t i) const { return {x[i], y[i], z[i]}; }
  bool has_intensity() const { return intensity != nullptr; }
};

// The cloud's move-compensated world points; `with_intensity` false for sources that carry
// none (a 3DTK .3d decodes every intensity as 0).
inline PointsView world_points(const Cloud& c, bool with_intensity = true) {
  return {c.x.data(), c.y.data(), c.z.data(), with_intensity ? c.intensity.data() : nullptr,
          c.size()};
}

}  // namespace yawscan::core::registration
