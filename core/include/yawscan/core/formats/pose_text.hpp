// A rigid pose typed on a command line or read from a small text file, in one of three forms
// (numbers separated by commas and/or spaces):
//   x,y,yaw                       planar: metres, degrees
//   x,y,z,roll,pitch,yaw          metres, degrees; R = Rz(yaw) Ry(pitch) Rx(roll)
//   16 numbers                    a 4x4 matrix, row by row; last row 0 0 0 1, rotation
//                                 orthonormal within 1e-6 (then re-orthonormalised)
// Pure; errors say which form was expected.
#pragma once

#include <string>
#include <string_view>

#include <Eigen/Geometry>

#include "yawscan/core/error.hpp"

namespace yawscan::core::formats {

Expected<Eigen::Isometry3d> parse_pose_text(std::string_view text);

// The pose as 6 numbers "x,y,z,roll,pitch,yaw" (metres, degrees) that parse back to it.
std::string format_pose_text(const Eigen::Isometry3d& pose);

}  // namespace yawscan::core::formats
