// A whole 3D scan taken by a robot standing still (paper 000's stop-and-scan): every beam of
// every line cast from the true pose through the beam model (noise, mixed pixels, intensity), the
// people where they are when the line is measured. The cloud is what the daemon's assembler would
// make of it with a perfect odometry: world and sensor points, range, angles, intensity, line and
// beam, the base pose as its origin. For registration tests, benchmarks and the reconstruction
// loop's ground truth; the real-time path runs the LMS and the drive instead (world_scene.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/scanner_geometry.hpp"
#include "yawscan/sim/world/beam_model.hpp"
#include "yawscan/sim/world/ray_caster.hpp"

namespace yawscan::sim {

struct StaticScanConfig {
  core::ScannerMount mount;
  int lines = 360;  // drive positions over one turn_per_scan_rad()
  int beams = 181;  // over the fan's 180 deg, both ends included
  double min_range_m = 0.1;
  double time_s = 0.0;  // simulated time of the first line: where the people are
  // Each line is measured this much after the one before (the LMS's 75 Hz): the people walk on
  // during the scan, as they do past a real one. 0: all at time_s.
  double line_period_s = 1.0 / 75.0;
};

// The LMS 2xx measures each mirror revolution (75 Hz) on a 1 deg raster; a finer fan is
// interlaced over revolutions (0.5 deg: two, offset by half a degree), so a 361-beam line takes
// 1/37.5 s.
double lms_line_period_s(int beams);

// A whole scan's duration: every line at its period.
double scan_duration_s(const StaticScanConfig& config);

// Which points hit a person (for the masking figures): one flag per cloud point.
struct StaticScan {
  core::Cloud cloud;
  std::vector<bool> dynamic;
};

StaticScan static_scan(const world::RayCaster& caster, world::BeamModel& beams,
                       const StaticScanConfig& config, const Eigen::Isometry3d& base_pose);

// A scan made while the robot moves, as the turning scanner makes them while driving: line l
// cast from `line_poses[l]` (config.lines is their number; the drive turns one line per pose),
// which is its track pose; the origin is the middle line's pose and time (where a rigid fit of
// the whole scan is best determined). The people walk on.
StaticScan moving_scan(const world::RayCaster& caster, world::BeamModel& beams,
                       const StaticScanConfig& config,
                       const std::vector<Eigen::Isometry3d>& line_poses);

// The daemon's default mount (config/yawscand.yaml): the drive 0.55 m above the base, 0.1 m
// ahead, the LMS 0.1 m above the flange.
core::ScannerMount default_mount();

}  // namespace yawscan::sim
