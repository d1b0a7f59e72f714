#include "yawscan/core/formats/pose_text.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/SVD>

#include "codec_util.hpp"

namespace yawscan::core::formats {
namespace {

using detail::parse_error;

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Isometry3d from_euler(double x, double y, double z, double roll, double pitch, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(yaw * kDeg, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch * kDeg, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll * kDeg, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

}  // namespace

Expected<Eigen::Isometry3d> parse_pose_text(std::string_view text) {
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find_first_of(", \t\r\n", pos);
    const std::string_view token =
        text.substr(pos, end == std::string_view::npos ? text.size() - pos : end - pos);
    pos = end == std::string_view::npos ? text.size() : end + 1;
    if (token.empty()) continue;
    const auto d = detail::parse_double(token);
    if (!d || !std::isfinite(*d)) {
      return parse_error("pose " + detail::quoted(text) + ": " + detail::quoted(token) +
                         " is not a finite number");
    }
    v.push_back(*d);
    if (v.size() > 16) break;  // too many for any form
  }
  if (v.size() == 3) return from_euler(v[0], v[1], 0.0, 0.0, 0.0, v[2]);
  if (v.size() == 6) return from_euler(v[0], v[1], v[2], v[3], v[4], v[5]);
  if (v.size() == 16) {
    Eigen::Matrix4d m;
    for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = v[std::size_t(k)];
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    // Written so that NaN (1e200 squared minus itself) fails them too.
    if (!((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() <= 1e-6) ||
        !(r.determinant() > 0.0) || m.row(3).head<3>().norm() != 0.0 || m(3, 3) != 1.0) {
      return parse_error("pose " + detail::quoted(text) +
                         ": not a rigid 4x4 transform (rotation not orthonormal or last row "
                         "not 0 0 0 1)");
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = svd.matrixU() * svd.matrixV().transpose();
    t.translation() = m.topRightCorner<3, 1>();
    return t;
  }
  return parse_error("pose " + detail::quoted(text) +
                     ": expected x,y,yaw or x,y,z,roll,pitch,yaw (metres, degrees) or 16 numbers "
                     "of a 4x4 matrix row by row");
}

std::string format_pose_text(const Eigen::Isometry3d& pose) {
  // R = Rz(yaw) Ry(pitch) Rx(roll), pitch in [-90, 90] deg (Eigen's eulerAngles() may return
  // the equivalent triple with angles near 180 deg instead).
  const Eigen::Matrix3d& r = pose.linear();
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2)), yaw = std::atan2(r(1, 0), r(0, 0));
  const Eigen::Vector3d e(yaw, pitch, roll);
  std::string out;
  const double values[6] = {pose.translation().x(),
                            pose.translation().y(),
                            pose.translation().z(),
                            e[2] / kDeg,
                            e[1] / kDeg,
                            e[0] / kDeg};
  for (int k = 0; k < 6; ++k) {
    if (k) out += ',';
    detail::append_double(out, values[k]);
  }
  return out;
}

}  // namespace yawscan::core::formats
