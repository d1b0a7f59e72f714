// The wheel-space odometry model: wheel travel read back from increments, the increment's
// covariance against Monte-Carlo wheel noise, and the recursive accumulator's F and Q against the
// composed chain's numeric Jacobians and against sampling.
#include "yawscan/core/map2d/odometry_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace yawscan::core::map2d {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Vector3d vec(const Pose2& p) { return {p.x, p.y, p.yaw}; }
Pose2 pose(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Sample covariance of the arc increment when each wheel's travel gets N(0, k|s| + floor).
Eigen::Matrix3d sampled_increment_cov(double left, double right, const OdometryNoise& noise,
                                      int samples, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const double sl = std::sqrt(noise.k_left * std::abs(left) + noise.floor_m2);
  const double sr = std::sqrt(noise.k_right * std::abs(right) + noise.floor_m2);
  const Eigen::Vector3d mean = vec(arc_increment(left, right, noise.wheelbase_m));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i = 0; i < samples; ++i) {
    const Eigen::Vector3d d =
        vec(arc_increment(left + sl * n(rng), right + sr * n(rng), noise.wheelbase_m)) - mean;
    cov += d * d.transpose();
  }
  return cov / samples;
}

// Each element within `rel` of the larger diagonal scale of its row/column.
void expect_cov_near(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, double rel) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double scale = std::sqrt(b(i, i) * b(j, j));
      EXPECT_NEAR(a(i, j), b(i, j), rel * scale) << "element (" << i << ", " << j << ")";
    }
  }
}

TEST(OdometryModel, WheelTravelInvertsTheArcModel) {
  const OdometryNoise noise;
  const double cases[][2] = {{0.5, 0.5},  {-0.3, -0.3}, {0.4, 0.6},   {-0.2, 0.2},
                             {0.1, -0.1}, {0.0, 0.3},   {-0.7, -0.1}, {0.3, 0.9}};
  for (const auto& c : cases) {
    const Pose2 u = arc_increment(c[0], c[1], noise.wheelbase_m);
    const WheelTravel w = wheel_travel(u, noise);
    EXPECT_NEAR(w.left_m, c[0], 1e-12) << c[0] << ", " << c[1];
    EXPECT_NEAR(w.right_m, c[1], 1e-12) << c[0] << ", " << c[1];
    EXPECT_NEAR(w.var_left_m2, noise.k_left * std::abs(c[0]) + noise.floor_m2, 1e-15);
    EXPECT_NEAR(w.var_right_m2, noise.k_right * std::abs(c[1]) + noise.floor_m2, 1e-15);
  }
}

TEST(OdometryModel, ArcLengthExceedsTheChordOnATurn) {
  // A quarter circle of radius 1: chord sqrt(2), arc pi/2.
  const OdometryNoise noise;
  const WheelTravel w = wheel_travel({1.0, 1.0, 0.5 * kPi}, noise);
  EXPECT_NEAR(0.5 * (w.left_m + w.right_m), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(w.right_m - w.left_m, noise.wheelbase_m * 0.5 * kPi, 1e-12);
}

TEST(OdometryModel, ArcJacobianMatchesCentralDifferences) {
  const double b = 0.5, eps = 1e-6;
  const double cases[][2] = {{0.5, 0.5}, {0.4, 0.6}, {-0.2, 0.2}, {0.3, 0.3 + 1e-4}, {0.0, 0.0}};
  for (const auto& c : cases) {
    const Eigen::Matrix<double, 3, 2> j = arc_jacobian(c[0], c[1], b);
    for (int k = 0; k < 2; ++k) {
      const double dl = k == 0 ? eps : 0.0, dr = k == 1 ? eps : 0.0;
      const Eigen::Vector3d num = (vec(arc_increment(c[0] + dl, c[1] + dr, b)) -
                                   vec(arc_increment(c[0] - dl, c[1] - dr, b))) /
                                  (2 * eps);
      EXPECT_LT((num - j.col(k)).norm(), 1e-8) << c[0] << ", " << c[1] << " column " << k;
    }
  }
}

TEST(OdometryModel, StraightMoveCovarianceMatchesMonteCarlo) {
  OdometryNoise noise;
  noise.k_left = 1e-3;
  noise.k_right = 2e-3;
  const Pose2 u = arc_increment(0.5, 0.5, noise.wheelbase_m);
  const Eigen::Matrix3d model = increment_covariance(u, noise);
  const Eigen::Matrix3d mc = sampled_increment_cov(0.5, 0.5, noise, 200000, 11);
  expect_cov_near(model, mc, 0.02);
  // Straight: along-track variance (k_l + k_r) s / 4, heading (k_l + k_r) s / b^2.
  EXPECT_NEAR(model(0, 0), ((1e-3 + 2e-3) * 0.5 + 2 * noise.floor_m2) / 4, 1e-12);
  EXPECT_NEAR(model(2, 2), ((1e-3 + 2e-3) * 0.5 + 2 * noise.floor_m2) / 0.25, 1e-12);
  // Unequal wheels couple the along-track and heading errors.
  EXPECT_GT(model(0, 2), 0.0);
}

TEST(OdometryModel, TurnInPlaceCovarianceMatchesMonteCarlo) {
  const OdometryNoise noise;
  const double s = noise.wheelbase_m * 0.25 * kPi;  // a quarter turn: each wheel b pi/4
  const Pose2 u = arc_increment(-s, s, noise.wheelbase_m);
  ASSERT_NEAR(u.yaw, 0.5 * kPi, 1e-12);
  ASSERT_NEAR(std::hypot(u.x, u.y), 0.0, 1e-12);
  const Eigen::Matrix3d model = increment_covariance(u, noise);
  const Eigen::Matrix3d mc = sampled_increment_cov(-s, s, noise, 200000, 12);
  expect_cov_near(model, mc, 0.02);
  // In place the position still wanders (the wheels' common error) but less than straight.
  EXPECT_GT(model(0, 0) + model(1, 1), 0.0);
  EXPECT_NEAR(model(2, 2), 2 * (noise.k_left * s + noise.floor_m2) / 0.25, 1e-12);
}

TEST(OdometryModel, ZeroMotionHasOnlyTheFloor) {
  const OdometryNoise noise;
  const Eigen::Matrix3d q = increment_covariance({}, noise);
  ASSERT_TRUE(q.allFinite());
  EXPECT_NEAR(q(2, 2), 2 * noise.floor_m2 / 0.25, 1e-20);
  EXPECT_NEAR(q(0, 0), noise.floor_m2 / 2, 1e-20);
}

TEST(OdometryModel, TiltChangePastTheHysteresisIsCountedNoiseWithinItIsNot) {
  std::mt19937 rng(31);
  std::normal_distribution<double> noise(0.0, 0.0005);  // the inclinometer's, per sample
  Eigen::Vector2d ref = Eigen::Vector2d::Zero();
  double counted = 0.0;
  for (int i = 0; i < 2000; ++i) {
    counted += tilt_change(ref, Eigen::Vector2d(noise(rng), noise(rng)), 0.0035);
  }
  EXPECT_EQ(counted, 0.0);
  // The front wheels climb a 12 cm step: the pitch goes to 0.24 rad and back as the rear follow.
  counted = 0.0;
  for (int i = 0; i <= 100; ++i) counted += tilt_change(ref, {-0.0024 * i, 0.0}, 0.0035);
  for (int i = 100; i >= 0; --i) counted += tilt_change(ref, {-0.0024 * i, 0.0}, 0.0035);
  // There and back, less the band once on the way up and twice on the turn back.
  EXPECT_NEAR(counted, 2 * 0.24 - 3 * 0.0035, 1e-9);
  EXPECT_NEAR(ref.x(), -0.0035, 1e-9);  // it trails the tilt by the band
  // Roll counts as pitch does; without a band every change counts.
  Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  EXPECT_NEAR(tilt_change(zero, {0.0, 0.01}, 0.0), 0.01, 1e-12);
}

TEST(OdometryModel, ATiltChangeAddsItsVarianceToEachWheel) {
  OdometryNoise noise;
  const Pose2 u = arc_increment(0.05, 0.05, noise.wheelbase_m);
  const WheelTravel level = wheel_travel(u, noise, 0.1);
  EXPECT_NEAR(level.var_left_m2, noise.k_left * 0.05 + noise.floor_m2, 1e-15);  // k_tilt 0
  noise.k_tilt_m2_per_rad = 0.03;
  const WheelTravel step = wheel_travel(u, noise, 0.1);
  EXPECT_NEAR(step.var_left_m2, level.var_left_m2 + 0.003, 1e-15);
  EXPECT_NEAR(step.var_right_m2, level.var_right_m2 + 0.003, 1e-15);
  EXPECT_EQ(wheel_travel(u, noise, -1.0).var_left_m2, level.var_left_m2);  // no negative change
  // Both wheels alike: along-track and heading grow by 0.003 / 2 and 2 x 0.003 / b^2.
  const Eigen::Matrix3d q0 = increment_covariance(u, noise);
  const Eigen::Matrix3d q1 = increment_covariance(u, noise, 0.1);
  EXPECT_NEAR(q1(0, 0) - q0(0, 0), 0.003 / 2, 1e-9);
  EXPECT_NEAR(q1(2, 2) - q0(2, 2), 2 * 0.003 / 0.25, 1e-9);
  OdometryAccumulator acc(noise);
  acc.add(u, 0.1);
  EXPECT_NEAR(acc.covariance()(2, 2), q1(2, 2), 1e-12);
}

TEST(OdometryModel, AdjointInverseMovesAPerturbationAcrossAnIncrement) {
  const Pose2 u{0.7, -0.3, 0.4};
  const Eigen::Matrix3d j = adjoint_inverse(u);
  const double eps = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(k) = eps;
    const Eigen::Vector3d num =
        (vec(u.inverse() * pose(d) * u) - vec(u.inverse() * pose(-d) * u)) / (2 * eps);
    EXPECT_LT((num - j.col(k)).norm(), 1e-8) << "column " << k;
  }
}

// A drive of small increments: an arc, a straight, a turn in place, backwards.
std::vector<std::pair<double, double>> wheel_steps() {
  std::vector<std::pair<double, double>> w;
  for (int i = 0; i < 20; ++i) w.emplace_back(0.004, 0.006);
  for (int i = 0; i < 20; ++i) w.emplace_back(0.005, 0.005);
  for (int i = 0; i < 10; ++i) w.emplace_back(-0.004, 0.004);
  for (int i = 0; i < 10; ++i) w.emplace_back(-0.003, -0.002);
  return w;
}

TEST(OdometryAccumulator, MatchesTheComposedChainsJacobians) {
  const OdometryNoise noise;
  const auto wheels = wheel_steps();
  std::vector<Pose2> u;
  for (const auto& [l, r] : wheels) u.push_back(arc_increment(l, r, noise.wheelbase_m));
  OdometryAccumulator acc(noise);
  for (const Pose2& s : u) acc.add(s);
  ASSERT_EQ(acc.steps(), static_cast<int>(u.size()));
  // The error after: ⊖U ⊕ d0 ⊕ (u_1 + δu_1) ⊕ ... ⊕ (u_n + δu_n).
  Pose2 total;
  for (const Pose2& s : u) total = total * s;
  EXPECT_NEAR(acc.increment().x, total.x, 1e-12);
  EXPECT_NEAR(acc.increment().y, total.y, 1e-12);
  EXPECT_NEAR(acc.increment().yaw, total.yaw, 1e-12);
  auto chain = [&](const Eigen::Vector3d& d0, std::size_t k, const Eigen::Vector3d& du) {
    Pose2 p = pose(d0);
    for (std::size_t i = 0; i < u.size(); ++i) p = p * (i == k ? pose(vec(u[i]) + du) : u[i]);
    return vec(total.inverse() * p);
  };
  const double eps = 1e-6;
  const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();
  Eigen::Matrix3d f_num, q_num = Eigen::Matrix3d::Zero();
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(c) = eps;
    f_num.col(c) = (chain(d, u.size(), kZero) - chain(-d, u.size(), kZero)) / (2 * eps);
  }
  for (std::size_t k = 0; k < u.size(); ++k) {
    Eigen::Matrix3d g;
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d(c) = eps;
      g.col(c) = (chain(kZero, k, d) - chain(kZero, k, -d)) / (2 * eps);
    }
    q_num += g * increment_covariance(u[k], noise) * g.transpose();
  }
  EXPECT_LT((acc.jacobian() - f_num).norm(), 1e-7);
  EXPECT_LT((acc.jacobian() - adjoint_inverse(total)).norm(), 1e-12);
  EXPECT_LT((acc.covariance() - q_num).norm(), 1e-6 * q_num.norm());
}

TEST(OdometryAccumulator, CovarianceMatchesMonteCarloOfTheWheels) {
  OdometryNoise noise;
  noise.k_left = 1e-3;
  noise.k_right = 1e-3;
  const auto wheels = wheel_steps();
  OdometryAccumulator acc(noise);
  Pose2 total;
  for (const auto& [l, r] : wheels) {
    const Pose2 s = arc_increment(l, r, noise.wheelbase_m);
    acc.add(s);
    total = total * s;
  }
  std::mt19937 rng(21);
  std::normal_distribution<double> n(0.0, 1.0);
  const int samples = 40000;
  Eigen::Matrix3d mc = Eigen::Matrix3d::Zero();
  for (int i = 0; i < samples; ++i) {
    Pose2 p;
    for (const auto& [l, r] : wheels) {
      const double nl = std::sqrt(noise.k_left * std::abs(l) + noise.floor_m2) * n(rng);
      const double nr = std::sqrt(noise.k_right * std::abs(r) + noise.floor_m2) * n(rng);
      p = p * arc_increment(l + nl, r + nr, noise.wheelbase_m);
    }
    const Eigen::Vector3d d = vec(total.inverse() * p);
    mc += d * d.transpose();
  }
  mc /= samples;
  expect_cov_near(acc.covariance(), mc, 0.04);
}

TEST(OdometryAccumulator, ResetReturnsToTheIdentity) {
  OdometryAccumulator acc;
  acc.add({0.1, 0.0, 0.05});
  acc.reset();
  EXPECT_EQ(acc.steps(), 0);
  EXPECT_TRUE(acc.jacobian().isIdentity());
  EXPECT_TRUE(acc.covariance().isZero());
  EXPECT_EQ(acc.increment().x, 0.0);
  acc.add({});  // zero motion stays finite
  EXPECT_TRUE(acc.covariance().allFinite());
  EXPECT_TRUE(acc.jacobian().isIdentity());
}

}  // namespace
}  // namespace yawscan::core::map2d
