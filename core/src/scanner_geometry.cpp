// Scanner geometry (see header).
#include "yawscan/core/scanner_geometry.hpp"

#include <cmath>
#include <numbers>

namespace yawscan::core {

Eigen::Vector3d beam_direction(ScanPattern pattern, double beam_rad) {
  const double s = std::sin(beam_rad), c = std::cos(beam_rad);
  return pattern == ScanPattern::kYawing ? Eigen::Vector3d(s, 0.0, -c) : Eigen::Vector3d(c, 0.0, s);
}

BeamRay beam_in_base(const ScannerMount& mount, double drive_rad, double beam_rad) {
  const Eigen::AngleAxisd turn(drive_rad, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d origin_drive = turn * mount.lms_in_drive;
  const Eigen::Vector3d dir_drive = turn * beam_direction(mount.pattern, beam_rad);
  return {mount.drive_in_base * origin_drive, mount.drive_in_base.linear() * dir_drive};
}

Eigen::Vector3d point_in_drive(const ScannerMount& mount, double drive_rad, double beam_rad,
                               double range_m) {
  const Eigen::AngleAxisd turn(drive_rad, Eigen::Vector3d::UnitZ());
  return turn * (mount.lms_in_drive +
                 (range_m - mount.range_bias_m) * beam_direction(mount.pattern, beam_rad));
}

double turn_per_scan_rad(ScanPattern pattern) {
  return pattern == ScanPattern::kYawing ? 2.0 * std::numbers::pi : std::numbers::pi;
}

}  // namespace yawscan::core
