// Dynamic-object masking (paper 000 §6.1). A yawing scanner measures one vertical line at a time;
// a person walking through the scene is caught by only the lines measured while they passed, so
// in the scan they are a narrow band of lines whose ranges break away from the surface their
// neighbouring lines see on both sides, and the laser's salt-and-pepper noise is a band one line
// wide. The horizontal mask: along each beam (the same elevation in every line), a run of at
// most `max_width_lines` consecutive lines is masked when every point in it differs in range
// from the line just before the run, and the line just after the run agrees with that one again
// (the background continues behind). Runs at the edge of the scan, beside no-returns or wider
// than the mask are kept. Optionally the run must differ in intensity as well (the paper's
// "different range and intensity"). A cloud whose line and beam numbers span a grid far larger
// than its points (no scan's) is left unmasked. Pure; the per-point flags are the caller's (no
// allocation when `grid` and `masked` have the capacity).
#pragma once

#include <cstdint>
#include <vector>

#include "yawscan/core/cloud.hpp"

namespace yawscan::core {

struct DynamicMaskConfig {
  int max_width_lines = 3;            // 0: off
  double range_tolerance_m = 0.05;    // two ranges agree within max(this, ...
  double range_tolerance_rel = 0.02;  // ... this x range)
  // > 0: every point of the run must also differ in intensity from the background by this much
  // (intensities 0..1); 0: range alone.
  double intensity_step = 0.0;
  // A yawing scan that covers the full turn: its last line neighbours its first.
  bool wrap = true;
};

struct DynamicMaskStats {
  std::size_t masked = 0;
  std::size_t runs = 0;
};

// masked[i] is set for the cloud's point i (resized to cloud.size()). `grid` is scratch.
DynamicMaskStats mask_dynamic(const Cloud& cloud, const DynamicMaskConfig& config,
                              std::vector<std::int32_t>& grid, std::vector<std::uint8_t>& masked);

// The cloud without its masked points (track and per-cloud fields kept).
Cloud without_masked(const Cloud& cloud, const std::vector<std::uint8_t>& masked);

}  // namespace yawscan::core
