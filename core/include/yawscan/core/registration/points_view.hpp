// A read-only view of a cloud's point positions (and intensities) for the registration code:
// three float arrays and an optional fourth, no copy. A Cloud has two sets (world and sensor
// frame); any structure-of-arrays source works.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "yawscan/core/cloud.hpp"

namespace yawscan::core::registration {

struct PointsView {
  const float* x = nullptr;
  const float* y = nullptr;
  const float* z = nullptr;
  const float* intensity = nullptr;  // nullptr: the source has none (3DTK "uos", PCD xyz)
  // The scan's organisation, when known (a daemon or simulator cloud): a point's neighbours on
  // the surface are its neighbours in line and beam. nullptr: unorganised (files without them).
  const std::uint32_t* line = nullptr;
  const std::uint16_t* beam = nullptr;
  std::size_t size = 0;

  Eigen::Vector3f at(std::size_t i) const { return {x[i], y[i], z[i]}; }
  bool has_intensity() const { return intensity != nullptr; }
  bool organised() const { return line != nullptr && beam != nullptr; }
};

// The cloud's move-compensated world points; `with_intensity` false for sources that carry
// none (a 3DTK .3d decodes every intensity as 0).
// Organised when any point has a non-zero line or beam (readers of files without those fields
// leave them 0).
inline PointsView world_points(const Cloud& c, bool with_intensity = true) {
  const bool organised = std::any_of(c.line.begin(), c.line.end(), [](auto l) { return l != 0; }) ||
                         std::any_of(c.beam.begin(), c.beam.end(), [](auto b) { return b != 0; });
  return {c.x.data(),
          c.y.data(),
          c.z.data(),
          with_intensity ? c.intensity.data() : nullptr,
          organised ? c.line.data() : nullptr,
          organised ? c.beam.data() : nullptr,
          c.size()};
}

}  // namespace yawscan::core::registration
