// Where an LMS beam points: the two scanning patterns of paper 001 (§II-A) and the scanner's
// mount on the robot. The scanDrive turns about its z axis (upright); the LMS sweeps its beam
// from 0 to 180 deg in a plane through that axis:
//  * yawing scan: the fan is vertical, 0 deg straight down, 90 deg horizontal (along the drive's
//    x axis at drive angle 0), 180 deg straight up; a 360 deg turn covers the full sphere;
//  * yawing scan top: the fan faces up, 0 deg horizontal along +x, 90 deg straight up, 180 deg
//    horizontal along -x; a 180 deg turn covers the upper hemisphere.
// The simulator (true geometry) and the assembler (calibrated geometry) both use this. Pure.
#pragma once

#include <Eigen/Geometry>

namespace yawscan::core {

enum class ScanPattern { kYawing, kYawingTop };

struct ScannerMount {
  ScanPattern pattern = ScanPattern::kYawing;
  // The drive frame in the robot base frame (z: the turning axis; x: drive angle 0).
  Eigen::Isometry3d drive_in_base = Eigen::Isometry3d::Identity();
  // The LMS's optical centre in the drive frame at drive angle 0 (it turns with the drive).
  Eigen::Vector3d lms_in_drive = Eigen::Vector3d::Zero();
  // The systematic range error of the unit: measured = true + range_bias_m.
  double range_bias_m = 0.0;
};

struct BeamRay {
  Eigen::Vector3d origin;     // in the base frame
  Eigen::Vector3d direction;  // unit, in the base frame
};

// Beam `beam_rad` (0..pi) in the drive frame before the drive turns.
Eigen::Vector3d beam_direction(ScanPattern pattern, double beam_rad);

// The ray of beam `beam_rad` at drive angle `drive_rad`, in the robot base frame.
BeamRay beam_in_base(const ScannerMount& mount, double drive_rad, double beam_rad);

// Where a measured range lands in the drive frame (not yet turned with the base): the drive turned
// by `drive_rad`, the LMS's offset, the bias-corrected range along the beam.
Eigen::Vector3d point_in_drive(const ScannerMount& mount, double drive_rad, double beam_rad,
                               double range_m);

// The drive turn that covers the pattern's field of view once (2 pi or pi).
double turn_per_scan_rad(ScanPattern pattern);

}  // namespace yawscan::core
