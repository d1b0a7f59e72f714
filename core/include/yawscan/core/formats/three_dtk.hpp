// 3DTK's "uos" scan files (slam6D, show): scanNNN.3d holds the points in the scan's own frame in
// centimetres in 3DTK's left-handed y-up frame, scanNNN.pose the scan's pose (cm, then Euler
// angles in degrees). Frames and the conversion (as 3DTK's own importers do it):
// docs/formats.md. Pure: text in, text out.
#pragma once

#include <string>
#include <string_view>

#include <Eigen/Geometry>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/error.hpp"

namespace yawscan::core::formats {

struct ThreeDtkScan {
  std::string points;  // the .3d file
  std::string pose;    // the .pose file
};

// With `reflectance`, a fourth column holds the intensity (the "uosr" variant).
ThreeDtkScan encode_3dtk(const Cloud& cloud, bool reflectance);

// The .3d text (3 or 4 columns, an optional legacy "W x H" first line) and the .pose text: the
// points back in the world frame (world = origin * local). Only x y z (and intensity) are in
// these files; the other point fields read as 0, the origin's time as 0.
Expected<Cloud> decode_3dtk(std::string_view points, std::string_view pose);

// The conversions, for tests and tools. A point in our frame (x forward, y left, z up; metres)
// in 3DTK's (x right, y up, z forward; centimetres): (-100 y, 100 z, 100 x).
Eigen::Vector3d to_3dtk_point(const Eigen::Vector3d& p_m);
Eigen::Vector3d from_3dtk_point(const Eigen::Vector3d& p_cm);

// A pose as 3DTK's .pose numbers: translation in cm and angles rx ry rz in degrees such that
// 3DTK's EulerToMatrix4 (R = Rx(rx) Ry(ry) Rz(rz), column vectors) gives the same motion.
struct ThreeDtkPose {
  Eigen::Vector3d translation_cm = Eigen::Vector3d::Zero();
  Eigen::Vector3d angles_deg = Eigen::Vector3d::Zero();
};
ThreeDtkPose to_3dtk_pose(const Eigen::Isometry3d& pose);
Eigen::Isometry3d from_3dtk_pose(const ThreeDtkPose& pose);

// A 3DTK 4x4 transform (3DTK's frame, cm) as the same motion in ours (metres).
Eigen::Isometry3d from_3dtk_matrix(const Eigen::Matrix4d& m);

// A slam6D .frames file: one line per registration step, 16 numbers (a 4x4 matrix in OpenGL
// column-major order, translation in elements 13-15, cm) and a type code. Returns the last line's
// pose in our frame: where slam6D put the scan in the first scan's frame.
Expected<Eigen::Isometry3d> decode_3dtk_frames(std::string_view text);

}  // namespace yawscan::core::formats
