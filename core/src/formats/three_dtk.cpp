// 3DTK "uos"/"uosr" codec (see three_dtk.hpp). The frame change and the Euler convention are
// 3DTK's: src/ros/tdtkroswrapper.cc (pointcloud2scan, ros2frames) and
// include/slam6d/globals.icc (EulerToMatrix4, Matrix4ToEuler) in github.com/3DTK/3DTK.
#include "yawscan/core/formats/three_dtk.hpp"

#include <cmath>
#include <numbers>
#include <optional>

#include <Eigen/SVD>

#include "codec_util.hpp"

namespace yawscan::core::formats {

using namespace detail;

namespace {

// Ours (x forward, y left, z up) to 3DTK's axes (x right, y up, z forward): a reflection.
Eigen::Matrix3d axes() {
  Eigen::Matrix3d p;
  p << 0, -1, 0,  //
      0, 0, 1,    //
      1, 0, 0;
  return p;
}

constexpr double kDeg = 180.0 / std::numbers::pi;

// "360 x 225": the scan size line old 3DTK files start with (scanio/helper.cc uosHeaderTest).
bool is_size_line(const std::vector<std::string_view>& w) {
  return w.size() == 3 && w[1] == "x" && parse_uint(w[0]) && parse_uint(w[2]);
}

}  // namespace

Eigen::Vector3d to_3dtk_point(const Eigen::Vector3d& p_m) { return 100.0 * (axes() * p_m); }

Eigen::Vector3d from_3dtk_point(const Eigen::Vector3d& p_cm) {
  return axes().transpose() * p_cm / 100.0;
}

ThreeDtkPose to_3dtk_pose(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d p = axes();
  const Eigen::Matrix3d r = p * pose.linear() * p.transpose();
  ThreeDtkPose out;
  out.translation_cm = 100.0 * (p * pose.translation());
  // r = Rx(a) Ry(b) Rz(c): r(0,2) = sin b, r(1,2) = -sin a cos b, r(2,2) = cos a cos b,
  // r(0,1) = -cos b sin c, r(0,0) = cos b cos c.
  const double cos_b = std::hypot(r(1, 2), r(2, 2));
  const double b = std::atan2(r(0, 2), cos_b);
  double a = 0.0, c = 0.0;
  if (cos_b > 1e-9) {
    a = std::atan2(-r(1, 2), r(2, 2));
    c = std::atan2(-r(0, 1), r(0, 0));
  } else {  // b = +-90 deg: only a +- c is defined; take a = 0 (as Matrix4ToEuler does)
    c = std::atan2(r(1, 0), r(1, 1));
  }
  out.angles_deg = Eigen::Vector3d(a, b, c) * kDeg;
  return out;
}

Eigen::Isometry3d from_3dtk_pose(const ThreeDtkPose& pose) {
  const Eigen::Vector3d a = pose.angles_deg / kDeg;
  const Eigen::Matrix3d r3 = (Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()) *
                              Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()))
                                 .toRotationMatrix();
  const Eigen::Matrix3d p = axes();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = p.transpose() * r3 * p;
  t.translation() = p.transpose() * pose.translation_cm / 100.0;
  return t;
}

ThreeDtkScan encode_3dtk(const Cloud& cloud, bool reflectance) {
  ThreeDtkScan out;
  const Eigen::Isometry3d origin = cloud.origin.isometry();
  const Eigen::Isometry3d to_local = origin.inverse(Eigen::Isometry);
  out.points.reserve(cloud.size() * (reflectance ? 56 : 42));
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d world =
        Eigen::Vector3f(cloud.x[i], cloud.y[i], cloud.z[i]).cast<double>();
    const Eigen::Vector3d c = to_3dtk_point(to_local * world);
    append_double(out.points, c.x(), 9);
    out.points += ' ';
    append_double(out.points, c.y(), 9);
    out.points += ' ';
    append_double(out.points, c.z(), 9);
    if (reflectance) {
      out.points += ' ';
      append_float(out.points, cloud.intensity[i]);
    }
    out.points += '\n';
  }
  const ThreeDtkPose pose = to_3dtk_pose(origin);
  for (const Eigen::Vector3d* v : {&pose.translation_cm, &pose.angles_deg}) {
    for (int k = 0; k < 3; ++k) {
      append_double(out.pose, (*v)[k] + 0.0);  // + 0.0: no "-0"
      out.pose += k < 2 ? ' ' : '\n';
    }
  }
  return out;
}

Eigen::Isometry3d from_3dtk_matrix(const Eigen::Matrix4d& m) {
  // The same motion seen through the frame change: T(p) = from(M to(p)).
  auto apply = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector4d q = m * to_3dtk_point(p).homogeneous();
    return from_3dtk_point(q.head<3>());
  };
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = apply(Eigen::Vector3d::Zero());
  for (int k = 0; k < 3; ++k) t.linear().col(k) = apply(Eigen::Vector3d::Unit(k)) - t.translation();
  return t;
}

Expected<Eigen::Isometry3d> decode_3dtk_frames(std::string_view text) {
  std::optional<Eigen::Matrix4d> last;
  std::size_t pos = 0;
  for (std::size_t n = 1; pos < text.size(); ++n) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    const auto w = split_words(text.substr(pos, eol - pos));
    pos = eol + 1;
    if (w.empty()) continue;
    if (w.size() != 17) {
      return parse_error("3DTK .frames line " + std::to_string(n) + ": " +
                         std::to_string(w.size()) + " numbers (expected 16 and a type code)");
    }
    Eigen::Matrix4d m;
    for (int k = 0; k < 16; ++k) {
      const auto d = parse_double(w[std::size_t(k)]);
      if (!d || !std::isfinite(*d)) {
        return parse_error("3DTK .frames line " + std::to_string(n) + ": " +
                           quoted(w[std::size_t(k)]) + " is not a finite number");
      }
      m(k % 4, k / 4) = *d;  // column-major
    }
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    // Written so that NaN (1e200 squared minus itself) fails them too.
    if (!((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() <= 1e-4) ||
        !(r.determinant() > 0.0) || !(m.row(3).head<3>().norm() <= 1e-9) ||
        !(std::abs(m(3, 3) - 1.0) <= 1e-9)) {
      return parse_error(
          "3DTK .frames line " + std::to_string(n) +
          ": not a rigid transform (rotation not orthonormal or last row not 0 0 0 1)");
    }
    // Printed with 6 digits: the nearest rotation (SVD), so that the result is exactly rigid.
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
    m.topLeftCorner<3, 3>() = svd.matrixU() * svd.matrixV().transpose();
    last = m;
  }
  if (!last) return parse_error("3DTK .frames: no frame in the file");
  return from_3dtk_matrix(*last);
}

Expected<Cloud> decode_3dtk(std::string_view points, std::string_view pose_text) {
  // The pose: 6 numbers, cm and degrees.
  TokenCursor tokens(pose_text);
  double v[6];
  std::string_view token;
  for (double& x : v) {
    if (!tokens.next(token)) {
      return parse_error("3DTK .pose: expected 6 numbers (tx ty tz in cm, rx ry rz in degrees)");
    }
    const auto d = parse_double(token);
    if (!d || !std::isfinite(*d)) {
      return parse_error("3DTK .pose line " + std::to_string(tokens.line()) + ": " + quoted(token) +
                         " is not a finite number");
    }
    x = *d;
  }
  if (tokens.next(token)) {
    return parse_error("3DTK .pose line " + std::to_string(tokens.line()) +
                       ": more than 6 numbers (tx ty tz in cm, rx ry rz in degrees)");
  }
  ThreeDtkPose pose;
  pose.translation_cm = {v[0], v[1], v[2]};
  pose.angles_deg = {v[3], v[4], v[5]};
  const Eigen::Isometry3d origin = from_3dtk_pose(pose);

  Cloud cloud;
  cloud.origin.translation = origin.translation();
  cloud.origin.rotation = Eigen::Quaterniond(origin.linear()).normalized();

  std::size_t lines = 1;
  for (char ch : points) lines += ch == '\n';
  cloud.reserve(lines, 0);
  std::size_t pos = 0;
  bool first = true;
  for (std::size_t n = 1; pos < points.size(); ++n) {
    std::size_t eol = points.find('\n', pos);
    if (eol == std::string_view::npos) eol = points.size();
    const auto w = split_words(points.substr(pos, eol - pos));
    pos = eol + 1;
    if (w.empty()) continue;
    if (first && is_size_line(w)) {
      first = false;
      continue;
    }
    first = false;
    if (w.size() != 3 && w.size() != 4) {
      return parse_error("3DTK .3d line " + std::to_string(n) + ": " + std::to_string(w.size()) +
                         " columns (expected x y z [reflectance])");
    }
    double c[4] = {0, 0, 0, 0};
    for (std::size_t k = 0; k < w.size(); ++k) {
      const auto d = parse_double(w[k]);
      if (!d) {
        return parse_error("3DTK .3d line " + std::to_string(n) + ": " + quoted(w[k]) +
                           " is not a number");
      }
      c[k] = *d;
    }
    const Eigen::Vector3d world = origin * from_3dtk_point({c[0], c[1], c[2]});
    CloudPoint p;
    p.world = {to_float(world.x()), to_float(world.y()), to_float(world.z())};
    p.intensity = to_float(c[3]);
    cloud.push(p);
  }
  return cloud;
}

}  // namespace yawscan::core::formats
