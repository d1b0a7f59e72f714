// Virtual 2D scans (paper 001 §II-B): a finished 3D scan reduced to what a 2D SLAM needs. The
// points are moved into the levelled robot frame at the scan's reference time (the base's position
// and heading at its last line), projected onto the floor plane, and one point is kept per vertical
// raw line: the one farthest from the robot (two per line for the yawing-top pattern, one on each
// side of the fan), within a height band and a range window; by default the mean of the points
// within a few range sigmas of the farthest, which removes the maximum's bias behind the wall.
// Walls bound an indoor scene, so the farthest point of a vertical fan is most probably a wall;
// floor, ceiling and clutter in front are dropped. Optionally (the daemon's default) a line
// whose farthest surface ends low with something beyond it is marked an object, and one whose
// farthest surface hangs over open space (a lintel) gives no point.
//
// Two baselines from the same cloud, for comparison (paper 001 Fig. 4 and 6):
//  * kNearest: the nearest point per bearing bin in the band (what pointcloud_to_laserscan and
//    other 3D-to-2D converters do, made for obstacle avoidance);
//  * kNearest with a thin band at 0.5 m: what a plain horizontal 2D scanner at that height sees
//    (slice_config()).
// Every point gets a 2x2 covariance: range noise along the horizontal ray, the angular noise
// across it, and an isotropic term for the move compensation's residual. Pure; allocates the
// output only (reserve it for a steady state without allocation).
#pragma once

#include <cstdint>
#include <string_view>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/error.hpp"
#include "yawscan/core/map2d/types.hpp"

namespace yawscan::core::map2d {

enum class VirtualScanMethod { kFarthest, kNearest };

struct VirtualScanConfig {
  VirtualScanMethod method = VirtualScanMethod::kFarthest;
  double min_z_m = 0.3;  // height band in the robot frame (z up from the base origin): above the
  double max_z_m = 2.2;  // floors of rooms a step up, below ceilings seen through a door
  double min_range_m = 0.4;  // horizontal distance from the robot's centre
  double max_range_m = 25.0;
  double bearing_step_rad = 0.0174532925199;  // kNearest: the bin width (1 deg)
  double sigma_range_m = 0.015;               // LMS 291 range noise (1 sigma)
  double sigma_bearing_rad = 0.004;           // drive angle + beam direction (1 sigma)
  double sigma_motion_m = 0.01;  // residual of the move compensation, isotropic (1 sigma)
  // kFarthest: average the points within this many sigma_range_m of the farthest (0: the
  // farthest point alone, as the paper says, which sits 1.5-2.5 sigma behind the wall).
  double farthest_band_sigmas = 3.0;
  // kFarthest: a line's farthest surface (its consecutive points within the band of the
  // farthest's range, at least 5 sigma_range_m, at any height: a wall goes on to the ceiling)
  // that ends below this height (z up from the base origin) while the line saw something beyond
  // it (the ceiling, a wall behind) is an object standing free, not a wall: its point is marked
  // ScanPoint2::object. At most min_z_m: no check (the paper's rule).
  double farthest_min_top_m = 0.0;
  // kFarthest: a line whose farthest surface hangs over open space (the beam next to its lower
  // end went farther: a door's lintel, a table's edge, a beam) gives no point: it is not a wall
  // standing on the floor, and a lintel would join the wall's segments across the door.
  bool farthest_drop_overhangs = false;
  // The lines taken before the base's up axis (in the world) last differed from the reference
  // line's by more than this (a step crossed during the scan) are left out: across the crossing the
  // dead reckoning's heading is off by up to degrees (the wheels spin, the gyro is jolted), which
  // bends the scan where the filter would take it for a precise view. 0: every line.
  double max_tilt_change_rad = 0.0;
};

// The converters' baseline: nearest per 1 deg bin up to 2 m (obstacles the robot could hit; the
// ceiling above it would otherwise always be nearest).
VirtualScanConfig nearest_config(VirtualScanConfig base = {});
// The plain-2D-scanner baseline: nearest per 1 deg bin in [0.4, 0.6] m (a scanner at 0.5 m).
VirtualScanConfig slice_config(VirtualScanConfig base = {});

// "farthest", "nearest", "slice": the three ways the tools name; kParse otherwise.
Expected<VirtualScanConfig> virtual_scan_preset(std::string_view name, VirtualScanConfig base = {});

// The base's odometry pose projected onto the plane (x, y and the heading of its x axis).
Pose2 planar(const StampedPose& pose);
// The base's tilt: the world's vertical seen from the base, its horizontal part (about
// (-pitch, roll) in rad for small angles; zero on a level floor), what the SLAM's step noise
// watches.
Eigen::Vector2d tilt(const StampedPose& pose);

// The first line of `cloud` from which on the base's up axis (track poses, in the world) stays
// within `max_tilt_change_rad` of the last line's; 0 when it always does or the bound is not
// positive (see VirtualScanConfig::max_tilt_change_rad). A constant slope is steady at any
// heading.
std::uint32_t first_steady_line(const Cloud& cloud, double max_tilt_change_rad);

// The virtual scan of `cloud` into `out` (cleared first; its capacity is reused). The reference
// is the last track pose (the cloud's origin when the track is empty); out.odometry is it. Lines
// before first_steady_line() give no points.
void make_virtual_scan(const Cloud& cloud, const VirtualScanConfig& config, Scan2& out);

// The covariance of a planar point at `p` (robot frame) under `config`'s noise model.
Eigen::Matrix2d point_covariance(const Eigen::Vector2d& p, const VirtualScanConfig& config);

}  // namespace yawscan::core::map2d
