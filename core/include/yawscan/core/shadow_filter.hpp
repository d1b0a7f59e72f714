// Mixed pixels (veiling points): where the LMS's footprint straddles an edge it may report a
// range between the near and the far surface, a point floating in the air. Such points — and
// surfaces seen at grazing incidence — lie almost along the line of sight from their neighbour in
// the fan. The shadow test (as ROS laser_filters' ScanShadowsFilter does it): for each neighbour
// j within `window` beams, the angle at point j between the beam through j and the segment from j
// to point i; below `min_angle_rad` point i is dropped. Pure, in place, no allocation.
#pragma once

#include <cstddef>
#include <span>

namespace yawscan::core {

struct ShadowFilterConfig {
  double min_angle_rad = 0.0;  // 0: off
  int window = 1;              // neighbours on each side
};

// Sets the shadowed ranges to NaN; beams are `step_rad` apart; NaN ranges are no returns.
// Returns how many it dropped. `scratch` holds at least ranges.size() flags.
std::size_t filter_shadows(std::span<float> ranges, double step_rad,
                           const ShadowFilterConfig& config, std::span<bool> scratch);

}  // namespace yawscan::core
