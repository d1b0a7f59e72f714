// The SLAM's process model (paper 001 §III-B): a differential drive whose non-systematic errors
// live in wheel space (Chong & Kleeman): an odometry increment is read back as left/right wheel
// travel, each with a variance proportional to its distance, and propagated to the increment's
// covariance; an accumulator composes the high-rate increments between two observations into the
// process Jacobian F and noise Q of the robot's error state (docs/map2d.md "Odometry model").
#pragma once

#include <Eigen/Core>

#include "yawscan/core/map2d/types.hpp"

namespace yawscan::core::map2d {

// Wheel-space noise of a skid-steer indoor base. Each wheel's travel s has the variance
// k |s| + floor_m2 per increment. The defaults (σ 1.6 cm per wheel per metre; driving straight,
// 1.1 cm per metre along the track and 2.6° per metre of heading with the 0.5 m wheelbase) are
// deliberately pessimistic: a skid-steer base slips, and an over-confident process model makes
// the data association fail before the filter can notice.
struct OdometryNoise {
  double wheelbase_m = 0.5;  // effective track between the left and right wheels
  double k_left = 2.5e-4;    // m^2 per m of the left wheel's travel
  double k_right = 2.5e-4;   // m^2 per m of the right wheel's travel
  double floor_m2 = 1e-12;   // per wheel and increment (keeps a standing robot's Q regular)
  // Steps and thresholds: a wheel climbing or leaving an edge spins and is held back far beyond
  // k. While the base's tilt changes (the inclinometer's pitch and roll), each wheel's travel
  // variance grows by k_tilt per radian of the change (0: the paper's model, tilt ignored). The
  // change is measured past a hysteresis of tilt_deadband_rad, which the inclinometer's noise
  // stays within, so a level floor adds nothing (docs/map2d.md "Odometry model").
  double k_tilt_m2_per_rad = 0.0;
  double tilt_deadband_rad = 0.0035;
};

// The tilt change past the hysteresis: `reference` (the tilt last counted) follows `tilt` (the
// base's, core::map2d::tilt: about (-pitch, roll) in rad) once they are more than
// `deadband_rad` apart, and the return value is how far it moved. Not finite: 0, unchanged.
double tilt_change(Eigen::Vector2d& reference, const Eigen::Vector2d& tilt, double deadband_rad);

// An increment read back as the travel of each wheel, with the travel's variances.
struct WheelTravel {
  double left_m = 0.0, right_m = 0.0;
  double var_left_m2 = 0.0, var_right_m2 = 0.0;
};

// The wheels' travel that makes the increment (the pose after, in the robot frame before) along a
// circular arc: Δs = arc length (from the chord's projection on the mid-arc heading, so a
// sideways slip of the odometry counts as no travel), s_l = Δs − bΔθ/2, s_r = Δs + bΔθ/2. The
// base's tilt changed by `tilt_change_rad` during the increment (see OdometryNoise).
WheelTravel wheel_travel(const Pose2& increment, const OdometryNoise& noise,
                         double tilt_change_rad = 0.0);

// The kinematic model: the increment a drive of (left_m, right_m) along a circular arc makes.
Pose2 arc_increment(double left_m, double right_m, double wheelbase_m);

// ∂(x, y, yaw of the arc increment) / ∂(left_m, right_m).
Eigen::Matrix<double, 3, 2> arc_jacobian(double left_m, double right_m, double wheelbase_m);

// The 3x3 covariance of the increment's (x, y, yaw), expressed in the robot frame before it.
Eigen::Matrix3d increment_covariance(const Pose2& increment, const OdometryNoise& noise,
                                     double tilt_change_rad = 0.0);

// d ↦ ⊖a ⊕ d ⊕ a for a small planar perturbation d = (dx, dy, dyaw): a perturbation in the
// frame before `a`, seen in the frame after it. For an increment u this is the process Jacobian
// J1(u) of the robot-frame error state (x_true = x_est ⊕ d): d_after = J1 d_before + J2 δu, where
// J2 = diag(R(u)ᵀ, 1) carries the increment's own error δu.
Eigen::Matrix3d adjoint_inverse(const Pose2& a);

// Composes the high-rate odometry between two observations. Starting from the identity, each
// increment u_k gives U ← U ⊕ u_k, F ← J1(u_k) F, Q ← J1(u_k) Q J1(u_k)ᵀ + J2 Q(u_k) J2ᵀ, so that
// the error state after all of them is F · (error before) + noise of covariance Q.
class OdometryAccumulator {
 public:
  explicit OdometryAccumulator(OdometryNoise noise = {});

  void add(const Pose2& increment, double tilt_change_rad = 0.0);
  void reset();  // back to the identity (F = I, Q = 0)

  const Pose2& increment() const { return total_; }         // U, in the frame at reset()
  const Eigen::Matrix3d& jacobian() const { return f_; }    // F
  const Eigen::Matrix3d& covariance() const { return q_; }  // Q, in the frame after U
  int steps() const { return steps_; }
  const OdometryNoise& noise() const { return noise_; }

 private:
  OdometryNoise noise_;
  Pose2 total_;
  Eigen::Matrix3d f_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d q_ = Eigen::Matrix3d::Zero();
  int steps_ = 0;
};

}  // namespace yawscan::core::map2d
