// The wheel-space odometry model and its recursive accumulator (see header).
#include "yawscan/core/map2d/odometry_model.hpp"

#include <algorithm>
#include <cmath>

namespace yawscan::core::map2d {
namespace {

constexpr double kSeries = 1e-2;  // below this |angle|, Taylor series (no cancellation)

// sin(a) / a.
double sinc(double a) {
  if (std::abs(a) < kSeries) return 1.0 - a * a / 6.0 + a * a * a * a / 120.0;
  return std::sin(a) / a;
}

// The arc's chord factors: x = Δs g(Δθ), y = Δs h(Δθ), with their derivatives.
struct ArcFactors {
  double g, h, dg, dh;
};

ArcFactors arc_factors(double t) {
  const double t2 = t * t;
  if (std::abs(t) < kSeries) {
    return {1.0 - t2 / 6.0 + t2 * t2 / 120.0, t / 2.0 - t * t2 / 24.0 + t * t2 * t2 / 720.0,
            -t / 3.0 + t * t2 / 30.0, 0.5 - t2 / 8.0 + t2 * t2 / 144.0};
  }
  const double s = std::sin(t), c = std::cos(t);
  return {s / t, (1.0 - c) / t, (t * c - s) / t2, (t * s - 1.0 + c) / t2};
}

double wheel_variance(double k, double travel_m, double floor_m2) {
  return k * std::abs(travel_m) + floor_m2;
}

}  // namespace

double tilt_change(Eigen::Vector2d& reference, const Eigen::Vector2d& tilt, double deadband_rad) {
  if (!tilt.allFinite() || !reference.allFinite()) return 0.0;  // unknown: nothing counted
  const Eigen::Vector2d d = tilt - reference;
  const double n = d.norm();
  const double excess = n - std::max(0.0, deadband_rad);
  if (!(excess > 0.0)) return 0.0;
  reference += d * (excess / n);
  return excess;
}

WheelTravel wheel_travel(const Pose2& increment, const OdometryNoise& noise,
                         double tilt_change_rad) {
  const double dtheta = increment.yaw;
  const double half = 0.5 * dtheta;
  // On an arc the chord points along the mid-arc heading and is sinc(Δθ/2) of the arc's length.
  const double chord = increment.x * std::cos(half) + increment.y * std::sin(half);
  const double ds = chord / sinc(half);
  WheelTravel w;
  w.left_m = ds - 0.5 * noise.wheelbase_m * dtheta;
  w.right_m = ds + 0.5 * noise.wheelbase_m * dtheta;
  const double step = noise.k_tilt_m2_per_rad * std::max(0.0, tilt_change_rad);
  w.var_left_m2 = wheel_variance(noise.k_left, w.left_m, noise.floor_m2) + step;
  w.var_right_m2 = wheel_variance(noise.k_right, w.right_m, noise.floor_m2) + step;
  return w;
}

Pose2 arc_increment(double left_m, double right_m, double wheelbase_m) {
  const double ds = 0.5 * (left_m + right_m);
  const double dtheta = (right_m - left_m) / wheelbase_m;
  const ArcFactors f = arc_factors(dtheta);
  return {ds * f.g, ds * f.h, wrap_angle(dtheta)};
}

Eigen::Matrix<double, 3, 2> arc_jacobian(double left_m, double right_m, double wheelbase_m) {
  const double ds = 0.5 * (left_m + right_m);
  const double dtheta = (right_m - left_m) / wheelbase_m;
  const ArcFactors f = arc_factors(dtheta);
  const double b = wheelbase_m;
  Eigen::Matrix<double, 3, 2> j;
  j << 0.5 * f.g - ds * f.dg / b, 0.5 * f.g + ds * f.dg / b,  //
      0.5 * f.h - ds * f.dh / b, 0.5 * f.h + ds * f.dh / b,   //
      -1.0 / b, 1.0 / b;
  return j;
}

Eigen::Matrix3d increment_covariance(const Pose2& increment, const OdometryNoise& noise,
                                     double tilt_change_rad) {
  const WheelTravel w = wheel_travel(increment, noise, tilt_change_rad);
  const Eigen::Matrix<double, 3, 2> j = arc_jacobian(w.left_m, w.right_m, noise.wheelbase_m);
  const Eigen::Vector2d var(w.var_left_m2, w.var_right_m2);
  return j * var.asDiagonal() * j.transpose();
}

Eigen::Matrix3d adjoint_inverse(const Pose2& a) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  // [Rᵀ, Rᵀ (−t_y, t_x)ᵀ; 0 0 1]
  Eigen::Matrix3d m;
  m << c, s, -a.y * c + a.x * s,  //
      -s, c, a.y * s + a.x * c,   //
      0.0, 0.0, 1.0;
  return m;
}

OdometryAccumulator::OdometryAccumulator(OdometryNoise noise) : noise_(noise) {}

void OdometryAccumulator::reset() {
  total_ = Pose2{};
  f_.setIdentity();
  q_.setZero();
  steps_ = 0;
}

void OdometryAccumulator::add(const Pose2& increment, double tilt_change_rad) {
  const Eigen::Matrix3d j1 = adjoint_inverse(increment);
  Eigen::Matrix3d j2 = Eigen::Matrix3d::Identity();
  j2.topLeftCorner<2, 2>() = increment.R().transpose();
  const Eigen::Matrix3d qk =
      j2 * increment_covariance(increment, noise_, tilt_change_rad) * j2.transpose();
  f_ = j1 * f_;
  q_ = j1 * q_ * j1.transpose() + qk;
  q_ = 0.5 * (q_ + q_.transpose());
  total_ = total_ * increment;
  ++steps_;
}

}  // namespace yawscan::core::map2d
