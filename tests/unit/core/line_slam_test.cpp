// LineSlam: the SPmodel pairing's Jacobians against central differences, and simulated drives
// (a room, a corridor, parallel walls) with wheel-noise odometry and noisy segments, fixed seeds:
// walls found to the cm, the pose consistent (NEES) and better than odometry, features extended,
// a parallel wall kept apart, short segments rejected, direction flips associated, no NaN.
#include "yawscan/core/map2d/line_slam.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <tuple>
#include <vector>

#include <Eigen/Eigenvalues>

namespace yawscan::core::map2d {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Vector3d vec(const Pose2& p) { return {p.x, p.y, p.yaw}; }
Pose2 pose(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// ---------------------------------------------------------------------------------------------
// Jacobians.

TEST(LineSlamJacobians, PairingMatchesCentralDifferences) {
  const double eps = 1e-6;
  const Pose2 robots[] = {{1.0, 2.0, 0.3}, {-3.0, 0.5, -2.5}};
  for (const Pose2& x : robots) {
    for (const double off : {0.0, 0.05, -0.3}) {
      // A feature and an observation of nearly the same line, their origins apart along it.
      const Pose2 obs{2.0, -1.0, 1.2};
      const Pose2 feature = x * obs * Pose2{1.5, 0.02, off};
      const LinePairing pa = line_pairing(x, feature, obs);
      EXPECT_NEAR(pa.h.y(), off, 1e-12);
      auto h = [&](const Eigen::Vector3d& dr, const Eigen::Vector2d& df,
                   const Eigen::Vector2d& de) {
        return line_pairing(x * pose(dr), feature * Pose2{0.0, df.x(), df.y()},
                            obs * Pose2{0.0, de.x(), de.y()})
            .h;
      };
      for (int c = 0; c < 3; ++c) {
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        d(c) = eps;
        const Eigen::Vector2d num = (h(d, {0, 0}, {0, 0}) - h(-d, {0, 0}, {0, 0})) / (2 * eps);
        EXPECT_LT((num - pa.robot.col(c)).norm(), 1e-8) << "robot column " << c;
      }
      for (int c = 0; c < 2; ++c) {
        Eigen::Vector2d d = Eigen::Vector2d::Zero();
        d(c) = eps;
        const Eigen::Vector2d nf = (h({0, 0, 0}, d, {0, 0}) - h({0, 0, 0}, -d, {0, 0})) / (2 * eps);
        EXPECT_LT((nf - pa.feature.col(c)).norm(), 1e-8) << "feature column " << c;
        const Eigen::Vector2d ne = (h({0, 0, 0}, {0, 0}, d) - h({0, 0, 0}, {0, 0}, -d)) / (2 * eps);
        EXPECT_LT((ne - pa.observation.col(c)).norm(), 1e-8) << "observation column " << c;
      }
    }
  }
}

TEST(LineSlamJacobians, NewFeatureMatchesCentralDifferences) {
  const double eps = 1e-6;
  const Pose2 x{1.0, 2.0, 0.7}, obs{3.0, -1.0, 2.0};
  const Pose2 f = x * obs;
  const Eigen::Matrix<double, 2, 3> j = new_feature_jacobian(obs);
  auto pf = [&](const Eigen::Vector3d& dr) {
    const Pose2 d = f.inverse() * (x * pose(dr)) * obs;
    return Eigen::Vector2d(d.y, d.yaw);
  };
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(c) = eps;
    EXPECT_LT(((pf(d) - pf(-d)) / (2 * eps) - j.col(c)).norm(), 1e-8) << "column " << c;
  }
}

TEST(LineSlamJacobians, ASegmentHeadingSigmaTurnsTheLineAboutTheRobot) {
  // sigma^2 more on alpha, r unchanged: in the middle frame d_yaw = d_alpha and d_y = s_mid
  // d_alpha (s_mid = -2 here: the middle (2, 2) is 2 m along t = (-1, 0) the other way).
  LineSegment seg;
  seg.alpha = kPi / 2;
  seg.r = 2.0;
  seg.cov << 1e-5, 2e-6, 2e-6, 1e-4;
  seg.p0 = {1.0, 2.0};
  seg.p1 = {3.0, 2.0};
  seg.points = 40;
  const double sigma = 0.002;
  const ObservedLine a = observed_line(seg), b = observed_line(seg, sigma);
  ASSERT_TRUE(a.valid && b.valid);
  Eigen::Matrix2d added;
  added << 4.0, -2.0, -2.0, 1.0;
  EXPECT_LT((b.cov - a.cov - sigma * sigma * added).norm(), 1e-15);
  EXPECT_EQ(observed_line(seg, 0.0).cov, a.cov);
  EXPECT_EQ(observed_line(seg, std::numeric_limits<double>::quiet_NaN()).cov, a.cov);
}

TEST(LineSlamJacobians, ObservedLineConvertsAlphaRCovarianceToTheMiddleFrame) {
  LineSegment seg;
  seg.alpha = 0.4;
  seg.r = 3.0;
  const Eigen::Vector2d n(std::cos(seg.alpha), std::sin(seg.alpha)), t(-n.y(), n.x());
  seg.p0 = seg.r * n + 1.0 * t;
  seg.p1 = seg.r * n + 4.0 * t;  // middle 2.5 m along the line from the normal's foot
  seg.cov << 1e-4, 2e-5, 2e-5, 3e-4;
  seg.points = 40;
  const ObservedLine o = observed_line(seg);
  ASSERT_TRUE(o.valid);
  EXPECT_NEAR(o.s0, -1.5, 1e-12);
  EXPECT_NEAR(o.s1, 1.5, 1e-12);
  EXPECT_NEAR(o.frame.yaw, seg.alpha + 0.5 * kPi, 1e-12);
  // (d_y, d_yaw) of the perturbed line (alpha + da, r + dr) in the middle frame, numerically.
  auto err = [&](double da, double dr) {
    const double a = seg.alpha + da, r = seg.r + dr;
    // Where the perturbed line crosses the frame's y axis, and its angle to the frame's x axis.
    const Eigen::Vector2d origin = o.frame.t(), ey = o.frame.R().col(1);
    const Eigen::Vector2d na(std::cos(a), std::sin(a));
    const double k = (r - na.dot(origin)) / na.dot(ey);
    return Eigen::Vector2d(k, da);
  };
  const double eps = 1e-7;
  Eigen::Matrix2d j;
  j.col(0) = (err(eps, 0) - err(-eps, 0)) / (2 * eps);
  j.col(1) = (err(0, eps) - err(0, -eps)) / (2 * eps);
  const Eigen::Matrix2d expected = j * seg.cov * j.transpose();
  EXPECT_LT((o.cov - expected).norm(), 1e-9);
  // The flipped frame keeps the variances and negates the correlation.
  const ObservedLine f = flipped(o);
  EXPECT_NEAR(f.cov(0, 0), o.cov(0, 0), 1e-15);
  EXPECT_NEAR(f.cov(0, 1), -o.cov(0, 1), 1e-15);
  EXPECT_NEAR(f.s0, -o.s1, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Simulation: walls in the world, a differential drive whose odometry gets the wheel noise the
// model assumes, and segments whose (d_y, d_yaw) at the middle get the noise they declare.

struct Wall {
  Eigen::Vector2d a, b;
};

struct Sim {
  std::vector<Wall> walls;
  OdometryNoise noise;
  double range_m = 15.0;
  double sigma_y = 0.01, sigma_yaw = 0.004, sigma_end = 0.02;
  int points = 50;
  std::mt19937 rng;
  std::normal_distribution<double> gauss{0.0, 1.0};
  Pose2 truth, odom;
  std::vector<int> wall_of;  // the last scan's segments' walls
  std::uint64_t scans = 0;

  Sim(std::vector<Wall> w, Pose2 start, std::uint32_t seed)
      : walls(std::move(w)), rng(seed), truth(start), odom(start) {}

  // One odometry step of (v, omega) for dt.
  void step(LineSlam& slam, double v, double omega, double dt) {
    const double b = noise.wheelbase_m;
    const double l = (v - 0.5 * omega * b) * dt, r = (v + 0.5 * omega * b) * dt;
    truth = truth * arc_increment(l, r, b);
    const double nl = std::sqrt(noise.k_left * std::abs(l) + noise.floor_m2) * gauss(rng);
    const double nr = std::sqrt(noise.k_right * std::abs(r) + noise.floor_m2) * gauss(rng);
    odom = odom * arc_increment(l + nl, r + nr, b);
    slam.predict_to(odom);
  }

  // A wall in the robot frame, clipped to the range circle; nullopt if (almost) none of it.
  std::optional<Wall> visible(const Wall& w) const {
    const Pose2 inv = truth.inverse();
    const Eigen::Vector2d a = inv.apply(w.a), d = inv.apply(w.b) - a;
    const double qa = d.squaredNorm(), qb = 2 * a.dot(d), qc = a.squaredNorm() - range_m * range_m;
    const double disc = qb * qb - 4 * qa * qc;
    if (disc <= 0) return std::nullopt;
    const double t0 = std::max(0.0, (-qb - std::sqrt(disc)) / (2 * qa));
    const double t1 = std::min(1.0, (-qb + std::sqrt(disc)) / (2 * qa));
    if ((t1 - t0) * std::sqrt(qa) < 0.3) return std::nullopt;
    return Wall{a + t0 * d, a + t1 * d};
  }

  LineSegment segment(const Wall& v) {
    const Pose2 e_true{0.5 * (v.a.x() + v.b.x()), 0.5 * (v.a.y() + v.b.y()),
                       std::atan2(v.b.y() - v.a.y(), v.b.x() - v.a.x())};
    const double half = 0.5 * (v.b - v.a).norm();
    const Pose2 e = e_true * Pose2{0.0, sigma_y * gauss(rng), sigma_yaw * gauss(rng)};
    const double s0 = -half + sigma_end * gauss(rng), s1 = half + sigma_end * gauss(rng);
    LineSegment seg;
    Eigen::Vector2d n = e.R().col(1);
    double r = n.dot(e.t());
    if (r < 0) {
      n = -n;
      r = -r;
    }
    seg.alpha = std::atan2(n.y(), n.x());
    seg.r = r;
    const Eigen::Vector2d t(-n.y(), n.x());
    seg.p0 = e.apply({s0, 0.0});
    seg.p1 = e.apply({s1, 0.0});
    if (t.dot(seg.p1) < t.dot(seg.p0)) std::swap(seg.p0, seg.p1);
    // (alpha, r) = J⁻¹ (d_y, d_yaw) at the middle, J⁻¹ = [0 1; −1 s_m].
    Eigen::Matrix2d j_inv;
    j_inv << 0.0, 1.0, -1.0, t.dot(e.t());
    const Eigen::Vector2d var(sigma_y * sigma_y, sigma_yaw * sigma_yaw);
    seg.cov = j_inv * var.asDiagonal() * j_inv.transpose();
    seg.points = points;
    return seg;
  }

  std::vector<LineSegment> scan() {
    std::vector<LineSegment> out;
    wall_of.clear();
    for (std::size_t i = 0; i < walls.size(); ++i) {
      if (const auto v = visible(walls[i])) {
        out.push_back(segment(*v));
        wall_of.push_back(static_cast<int>(i));
      }
    }
    return out;
  }

  // Drive (v, omega) for `seconds` at 100 Hz odometry, a scan every `scan_every` seconds.
  void drive(LineSlam& slam, double v, double omega, double seconds, double scan_every = 1.0) {
    const double dt = 0.01;
    const int n = static_cast<int>(std::lround(seconds / dt));
    const int every = static_cast<int>(std::lround(scan_every / dt));
    for (int i = 1; i <= n; ++i) {
      step(slam, v, omega, dt);
      if (i % every == 0) {
        const auto segs = scan();
        slam.observe(scans, mono_from_ns(static_cast<std::int64_t>(scans) * 1'000'000'000), segs);
        ++scans;
      }
    }
  }
};

std::vector<Wall> room(double w, double h) {
  return {{{0, 0}, {w, 0}}, {{w, 0}, {w, h}}, {{w, h}, {0, h}}, {{0, h}, {0, 0}}};
}

// Around the room: 6 m east, a quarter turn in place, 4 m north, ... back to the start.
void drive_rectangle(Sim& sim, LineSlam& slam) {
  for (int leg = 0; leg < 4; ++leg) {
    sim.drive(slam, 0.5, 0.0, leg % 2 == 0 ? 12.0 : 8.0);
    sim.drive(slam, 0.0, 0.5, kPi);
  }
}

// The robot-frame error of the estimate: truth = estimate ⊕ d.
Eigen::Vector3d pose_error(const Pose2& estimate, const Pose2& truth) {
  return vec(estimate.inverse() * truth);
}

// The feature whose line is closest (in angle, then offset) to the wall; its distance from the
// wall's endpoints and its angle to the wall.
struct WallFit {
  const MapFeature* feature = nullptr;
  double offset_m = 1e9, angle_rad = 1e9;
};
WallFit fit(const LineMap& map, const Wall& w) {
  WallFit best;
  const double wall_yaw = std::atan2(w.b.y() - w.a.y(), w.b.x() - w.a.x());
  for (const MapFeature& f : map.features) {
    const double angle = std::abs(wrap_angle(2 * (f.frame.yaw - wall_yaw))) / 2;  // mod pi
    const Pose2 inv = f.frame.inverse();
    const double offset = std::max(std::abs(inv.apply(w.a).y()), std::abs(inv.apply(w.b).y()));
    if (angle < 0.1 && offset < best.offset_m) best = {&f, offset, angle};
  }
  return best;
}

void expect_healthy(const LineSlam& slam) {
  const Eigen::MatrixXd p = slam.covariance();
  ASSERT_TRUE(p.allFinite());
  EXPECT_EQ((p - p.transpose()).cwiseAbs().maxCoeff(), 0.0);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(p);
  EXPECT_GT(es.eigenvalues().minCoeff(), -1e-12);
  EXPECT_TRUE(std::isfinite(slam.pose().x) && std::isfinite(slam.pose().yaw));
}

TEST(LineSlam, RoomWallsConvergeToTheCentimetre) {
  // The first scan at the (certain) start anchors the map in the world.
  Sim sim(room(10, 8), {2.0, 2.0, 0.0}, 3);
  LineSlam slam;
  slam.predict_to(sim.odom);
  sim.drive(slam, 0.0, 0.0, 0.01, 0.01);
  drive_rectangle(sim, slam);
  const LineMap& map = slam.map();
  EXPECT_EQ(map.features.size(), 4u);
  EXPECT_EQ(map.added, 4u);
  // The gate turns away about 1 % of good pairings (as ambiguous, not as new features).
  EXPECT_LE(map.rejected, map.observations / 50);
  EXPECT_EQ(map.matched + map.added + map.rejected, map.observations);
  EXPECT_EQ(map.path.size(), sim.scans);
  for (const Wall& w : sim.walls) {
    const WallFit f = fit(map, w);
    ASSERT_NE(f.feature, nullptr);
    EXPECT_LT(f.offset_m, 0.03);  // at the wall's ends, up to 5 m from the feature's middle
    EXPECT_LT(f.angle_rad, 0.003);
    EXPECT_GT(f.feature->length(), 0.95 * (w.b - w.a).norm());
    // The union of ~50 noisy endpoints (2 cm) per end grows a little past the wall.
    EXPECT_LT(f.feature->length(), (w.b - w.a).norm() + 0.25);
    EXPECT_GT(f.feature->observations, 30);
    // The marginal says cm too.
    EXPECT_LT(std::sqrt(f.feature->cov(0, 0)), 0.02);
  }
  expect_healthy(slam);
}

TEST(LineSlam, ConfirmedFeaturesKeepThoseSeenOftenEnoughAndTheRestWhole) {
  LineMap map;
  for (int obs : {1, 2, 1, 5}) {
    MapFeature f;
    f.id = static_cast<std::uint32_t>(map.features.size());
    f.observations = obs;
    map.features.push_back(f);
  }
  map.path.resize(3);
  map.observations = 9;
  map.matched = 5;
  map.added = 4;
  const LineMap c = confirmed_features(map, 2);
  ASSERT_EQ(c.features.size(), 2u);
  EXPECT_EQ(c.features[0].id, 1u);  // in the map's order
  EXPECT_EQ(c.features[1].id, 3u);
  EXPECT_EQ(c.path.size(), 3u);
  EXPECT_EQ(c.observations, 9u);
  EXPECT_EQ(c.matched, 5u);
  EXPECT_EQ(c.added, 4u);
  EXPECT_EQ(confirmed_features(map, 1).features.size(), 4u);
  EXPECT_TRUE(confirmed_features(map, 6).features.empty());
}

TEST(LineSlam, PoseIsConsistentAndBeatsOdometry) {
  // The first scan after 1 s of driving: the map inherits the start's heading error (2 deg).
  constexpr int kRuns = 100;
  double nees = 0.0, slam_err = 0.0, odom_err = 0.0;
  for (int run = 0; run < kRuns; ++run) {
    Sim sim(room(10, 8), {2.0, 2.0, 0.0}, static_cast<std::uint32_t>(100 + run));
    LineSlam slam;
    slam.predict_to(sim.odom);
    drive_rectangle(sim, slam);
    const Eigen::Vector3d d = pose_error(slam.pose(), sim.truth);
    nees += d.dot(slam.pose_cov().ldlt().solve(d));
    slam_err += std::hypot(d.x(), d.y());
    odom_err += pose_error(sim.odom, sim.truth).head<2>().norm();
  }
  nees /= kRuns;
  // 100 runs x 3 dof: the sum is chi2(300); 95 % band [253.0, 350.8] / 100.
  EXPECT_GT(nees, 2.53);
  EXPECT_LT(nees, 3.51);
  EXPECT_LT(slam_err, 0.25 * odom_err);
}

TEST(LineSlam, FeaturesExtendAsMoreOfTheWallIsSeen) {
  // A 30 m corridor 2 m wide, seen 6 m around the robot, driven 18 m along its middle.
  const std::vector<Wall> walls = {{{0, 0}, {30, 0}}, {{30, 2}, {0, 2}}};
  Sim sim(walls, {1.0, 1.0, 0.0}, 5);
  sim.range_m = 6.0;
  LineSlam slam;
  slam.predict_to(sim.odom);
  sim.drive(slam, 0.0, 0.0, 1.0);  // one scan standing
  ASSERT_EQ(slam.map().features.size(), 2u);
  const double first = slam.map().features[0].length();
  EXPECT_NEAR(first, 1.0 + std::sqrt(35.0), 0.1);  // from x = 0 to the range circle
  sim.drive(slam, 0.5, 0.0, 36.0);
  const LineMap& map = slam.map();
  EXPECT_EQ(map.features.size(), 2u);  // no new feature along the way
  for (const Wall& w : walls) {
    const WallFit f = fit(map, w);
    ASSERT_NE(f.feature, nullptr);
    // From x = 0 to 19 + 5.9: both ends within the endpoint noise (and odometry drift along x).
    EXPECT_GT(f.feature->length(), 24.0);
    EXPECT_LT(f.feature->length(), 26.5);
    EXPECT_LT(f.offset_m, 0.05);
    // The origin stays at the middle.
    EXPECT_NEAR(f.feature->s0, -f.feature->s1, 1e-9);
  }
  EXPECT_GT(map.features[0].length(), first + 15.0);
  expect_healthy(slam);
}

TEST(LineSlam, ParallelWallOneMetreAwayIsKeptApart) {
  // Two parallel walls 1 m apart (the far one seen above the near one in the virtual scan), and
  // an end wall; noisier odometry so that the prediction wanders by decimetres.
  const std::vector<Wall> walls = {{{0, 2}, {14, 2}}, {{0, 3}, {14, 3}}, {{14, -3}, {14, 4}}};
  Sim sim(walls, {1.0, 0.0, 0.0}, 9);
  sim.noise.k_left = sim.noise.k_right = 1e-3;
  LineSlamConfig config;
  config.odometry = sim.noise;
  LineSlam slam(config);
  slam.predict_to(sim.odom);
  std::uint32_t near_id = 0, far_id = 0;
  int scans = 0;
  const double dt = 0.01;
  for (int i = 0; i <= 2000; ++i) {
    if (i > 0) sim.step(slam, 0.5, 0.0, dt);
    if (i % 100 != 0) continue;
    const auto segs = sim.scan();
    slam.observe(sim.scans++, {}, segs);
    const auto as = slam.last_assignments();
    ASSERT_EQ(as.size(), segs.size());
    for (std::size_t k = 0; k < as.size(); ++k) {
      if (scans == 0) {
        ASSERT_EQ(as[k].outcome, LineSlam::Outcome::kAdded);
        if (sim.wall_of[k] == 0) near_id = as[k].feature_id;
        if (sim.wall_of[k] == 1) far_id = as[k].feature_id;
        continue;
      }
      ASSERT_EQ(as[k].outcome, LineSlam::Outcome::kMatched)
          << "scan " << scans << " wall " << sim.wall_of[k];
      const std::uint32_t expected = sim.wall_of[k] == 0 ? near_id : far_id;
      if (sim.wall_of[k] < 2) {
        EXPECT_EQ(as[k].feature_id, expected) << "scan " << scans;
      }
    }
    ++scans;
  }
  EXPECT_NE(near_id, far_id);
  EXPECT_EQ(slam.map().features.size(), 3u);
  EXPECT_LT(fit(slam.map(), walls[0]).offset_m, 0.05);
  EXPECT_LT(fit(slam.map(), walls[1]).offset_m, 0.05);
}

LineSegment segment_between(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, int points) {
  LineSegment s;
  const Eigen::Vector2d t = (p1 - p0).normalized();
  Eigen::Vector2d n(t.y(), -t.x());
  double r = n.dot(p0);
  if (r < 0) {
    n = -n;
    r = -r;
  }
  s.alpha = std::atan2(n.y(), n.x());
  s.r = r;
  s.cov << 1e-5, 0.0, 0.0, 1e-4;
  s.p0 = p0;
  s.p1 = p1;
  s.points = points;
  return s;
}

TEST(LineSlam, GateKeepsTheNearWallFromTheFarOneThatOverlapsMore) {
  // The near wall (y = 2) was first seen in part, the far one (y = 3) in full; now the near wall
  // is seen further. Its overlap with the far feature is larger: maximal overlap alone would
  // take the far wall, the gate on the infinite lines does not let it.
  auto run = [](double gate) {
    LineSlamConfig config;
    config.gate_chi2 = gate;
    config.ambiguity_chi2 = gate;
    LineSlam slam(config);
    slam.predict_to({});
    const LineSegment first[] = {segment_between({2, 2}, {6, 2}, 60),
                                 segment_between({0, 3}, {14, 3}, 60)};
    slam.observe(0, {}, first);
    const LineSegment again = segment_between({2, 2}, {12, 2}, 60);
    slam.observe(1, {}, std::span(&again, 1));
    return slam;
  };
  const LineSlam gated = run(9.21);
  ASSERT_EQ(gated.last_assignments()[0].outcome, LineSlam::Outcome::kMatched);
  EXPECT_EQ(gated.last_assignments()[0].feature_id, gated.map().features[0].id);
  EXPECT_NEAR(gated.map().features[0].length(), 10.0, 1e-6);  // extended to x = 12
  EXPECT_NEAR(gated.map().features[1].frame.y, 3.0, 1e-6);
  const LineSlam ungated = run(1e12);
  EXPECT_EQ(ungated.last_assignments()[0].feature_id, ungated.map().features[1].id);
}

TEST(LineSlam, ExtendingMovesTheOriginAndItsCovarianceToTheMiddle) {
  // A certain robot sees a wall in part (x 2..6), then further (x 2..12). The feature is the
  // fusion of both lines, its frame at the new middle (x = 7) with the covariance there.
  LineSlam slam;
  slam.predict_to({});
  const LineSegment first = segment_between({2, 2}, {6, 2}, 60);
  const LineSegment second = segment_between({2, 2}, {12, 2}, 60);
  slam.observe(0, {}, std::span(&first, 1));
  slam.observe(1, {}, std::span(&second, 1));
  ASSERT_EQ(slam.map().features.size(), 1u);
  const MapFeature& f = slam.map().features[0];
  EXPECT_NEAR(f.frame.x, 7.0, 1e-9);
  EXPECT_NEAR(f.s0, -5.0, 1e-9);
  EXPECT_NEAR(f.s1, 5.0, 1e-9);
  // Both observations' (d_y, d_yaw) at x = 7: the first moved 3 m along its line.
  Eigen::Matrix2d move;
  move << 1.0, 3.0, 0.0, 1.0;
  Eigen::Matrix2d r0 = observed_line(first).cov, r1 = observed_line(second).cov;
  // observed_line's frames point along -x here (alpha = -pi/2): the slide is -3 in their frame.
  ASSERT_NEAR(std::abs(observed_line(first).frame.yaw), kPi, 1e-12);
  move(0, 1) = -3.0;
  r0 = move * r0 * move.transpose();
  const Eigen::Matrix2d fused = (r0.inverse() + r1.inverse()).inverse();
  EXPECT_LT((f.cov - fused).norm(), 1e-3 * fused.norm());
}

TEST(LineSlam, FeaturesSeenMostlyAsObjectsAreLandmarksButNotPublishedWalls) {
  // A wall and a machine's face, seen three times; the machine's segment is mostly object
  // points (ScanPoint2::object), the wall's has a few. Both are matched and localise; the
  // published map keeps the wall.
  LineSlam slam;
  slam.predict_to({});
  for (int k = 0; k < 3; ++k) {
    LineSegment wall = segment_between({0, 3}, {8, 3}, 80),
                machine = segment_between({4, -1}, {4, 1}, 20);
    wall.object_points = 10;
    machine.object_points = k == 0 ? 8 : 15;  // first seen mostly as a wall: the majority counts
    const LineSegment segs[] = {wall, machine};
    slam.observe(static_cast<std::uint64_t>(k), mono_from_ns(k), segs);
  }
  const LineMap& map = slam.map();
  ASSERT_EQ(map.features.size(), 2u);
  EXPECT_EQ(map.features[0].observations, 3);
  EXPECT_EQ(map.features[0].object_observations, 0);
  EXPECT_EQ(map.features[1].observations, 3);
  EXPECT_EQ(map.features[1].object_observations, 2);
  const LineMap published = confirmed_features(map, 2);
  ASSERT_EQ(published.features.size(), 1u);
  EXPECT_EQ(published.features[0].id, map.features[0].id);
  EXPECT_EQ(object_features(map, 2), 1u);
  EXPECT_EQ(object_features(map, 4), 0u);  // not confirmed yet: tentative, not an object
}

TEST(LineSlam, IntegrationOrderDoesNotDependOnTheSegmentsOrder) {
  // Strongest observation first: the filter sorts the pairings itself.
  Sim sim(room(10, 8), {2.0, 2.0, 0.0}, 41);
  LineSlam a, b;
  a.predict_to(sim.odom);
  b.predict_to(sim.odom);
  for (int i = 1; i <= 400; ++i) {
    const double bl = sim.noise.wheelbase_m, dt = 0.01;
    const double l = (0.5 - 0.1 * bl) * dt, r = (0.5 + 0.1 * bl) * dt;
    sim.truth = sim.truth * arc_increment(l, r, bl);
    sim.odom = sim.odom * arc_increment(l * 1.02, r, bl);
    a.predict_to(sim.odom);
    b.predict_to(sim.odom);
    if (i % 100 != 0) continue;
    auto segs = sim.scan();
    a.observe(sim.scans, {}, segs);
    std::reverse(segs.begin(), segs.end());
    b.observe(sim.scans, {}, segs);
    ++sim.scans;
  }
  EXPECT_EQ(a.pose().x, b.pose().x);
  EXPECT_EQ(a.pose().y, b.pose().y);
  EXPECT_EQ(a.pose().yaw, b.pose().yaw);
}

TEST(LineSlam, ShortOrSparseUnmatchedSegmentsAreRejected) {
  LineSlam slam;
  slam.predict_to({});
  const LineSegment wall = segment_between({-3, 2}, {3, 2}, 60);
  ASSERT_EQ(slam.observe(0, {}, std::span(&wall, 1)).added, 1);
  const LineSegment segs[] = {
      segment_between({4, -1}, {4, -0.7}, 30),  // 0.3 m: too short
      segment_between({-4, -1}, {-4, 1}, 5),    // 2 m but 5 points: too sparse
      segment_between({0.5, 2}, {0.8, 2}, 4),   // short, sparse, but on the wall: matched
      segment_between({-2, -3}, {2, -3}, 40),   // a new wall
  };
  const auto rep = slam.observe(1, {}, segs);
  EXPECT_EQ(rep.observed, 4);
  EXPECT_EQ(rep.rejected, 2);
  EXPECT_EQ(rep.matched, 1);
  EXPECT_EQ(rep.added, 1);
  const auto as = slam.last_assignments();
  EXPECT_EQ(as[0].outcome, LineSlam::Outcome::kRejected);
  EXPECT_EQ(as[1].outcome, LineSlam::Outcome::kRejected);
  EXPECT_EQ(as[2].outcome, LineSlam::Outcome::kMatched);
  EXPECT_EQ(as[2].feature_id, slam.map().features[0].id);
  EXPECT_EQ(as[3].outcome, LineSlam::Outcome::kAdded);
  EXPECT_EQ(slam.map().features.size(), 2u);
  EXPECT_EQ(slam.map().rejected, 2u);
}

TEST(LineSlam, ACollinearSegmentWithoutOverlapIsNotMatched) {
  LineSlam slam;
  slam.predict_to({});
  const LineSegment wall = segment_between({-3, 2}, {0, 2}, 60);
  slam.observe(0, {}, std::span(&wall, 1));
  const LineSegment beyond = segment_between({0.5, 2}, {3, 2}, 60);  // past a 0.5 m doorway
  const auto rep = slam.observe(1, {}, std::span(&beyond, 1));
  EXPECT_EQ(rep.matched, 0);
  EXPECT_EQ(rep.added, 1);
}

// The room's walls seen without noise from `truth` (robot frame).
std::vector<LineSegment> room_segments(const Pose2& truth) {
  std::vector<LineSegment> out;
  const Pose2 inv = truth.inverse();
  for (const Wall& w : room(10, 8))
    out.push_back(segment_between(inv.apply(w.a), inv.apply(w.b), 60));
  return out;
}

TEST(LineSlam, JustOutsideTheGateIsAmbiguousNotANewFeature) {
  LineSlam slam;
  slam.predict_to({});
  const LineSegment first[] = {segment_between({-3, 2}, {3, 2}, 60),
                               segment_between({4, -2}, {4, 1}, 60)};
  slam.observe(0, {}, first);
  // The side wall again (matched), the front wall 5.5 cm off (d2 about 15: outside the gate,
  // inside the ambiguity gate) and 30 cm off (far outside both: another wall).
  const LineSegment second[] = {segment_between({4, -2}, {4, 1}, 60),
                                segment_between({-3, 2.055}, {3, 2.055}, 60),
                                segment_between({-3, 2.3}, {3, 2.3}, 60)};
  const auto rep = slam.observe(1, {}, second);
  const auto as = slam.last_assignments();
  EXPECT_EQ(as[0].outcome, LineSlam::Outcome::kMatched);
  EXPECT_EQ(as[1].outcome, LineSlam::Outcome::kAmbiguous);
  EXPECT_EQ(as[1].feature_id, slam.map().features[0].id);
  EXPECT_GT(as[1].mahalanobis2, 9.21);
  EXPECT_LT(as[1].mahalanobis2, 27.6);
  EXPECT_EQ(as[2].outcome, LineSlam::Outcome::kAdded);
  EXPECT_EQ(rep.ambiguous, 1);
  EXPECT_EQ(rep.rejected, 1);
  EXPECT_EQ(slam.map().features.size(), 3u);
}

TEST(LineSlam, ALongerSightingReplacesAFeatureSeenOnceJustOutsideItsGate) {
  // A glimpse of the front wall, 0.8 m of it 5.5 cm off, became a feature; the next scan sees
  // the wall whole, just outside that feature's gate. Seen once, the glimpse gave the robot no
  // information: it is removed exactly (the state is that of a filter that never had it, with
  // the glimpse first, between the side walls, or last in the map) and the whole wall becomes the
  // feature. Without the rule the wall stays ambiguous, turned away on every scan; a feature seen
  // twice is not replaced.
  struct Run {
    LineSlam::StepReport rep;
    std::vector<LineSlam::Assignment> as;
    LineSlam slam;
  };
  // The walls in the world; the robot stands at the origin for scan 0, then drives 0.5 m along
  // x (exact odometry, growing covariance) so that the features made later are correlated.
  auto seen = [](double x0, Eigen::Vector2d a, Eigen::Vector2d b, int n) {
    return segment_between(a - Eigen::Vector2d(x0, 0), b - Eigen::Vector2d(x0, 0), n);
  };
  auto run = [&](bool replace, int glimpses, int at) {
    LineSlamConfig config;
    config.replace_single_sightings = replace;
    Run r{{}, {}, LineSlam(config)};
    r.slam.predict_to({});
    const LineSegment glimpse0 = seen(0.0, {-0.4, 2.055}, {0.4, 2.055}, 12);
    std::vector<LineSegment> first = {seen(0.0, {4, -2}, {4, 1}, 60)};
    if (glimpses > 0 && at == 0) first.insert(first.begin(), glimpse0);
    r.slam.observe(0, {}, first);
    for (int i = 1; i <= 50; ++i) r.slam.predict_to({0.01 * i, 0.0, 0.0});
    std::vector<LineSegment> second = {seen(0.5, {4, -2}, {4, 1}, 60),
                                       seen(0.5, {-4, 1}, {-4, -2}, 60)};
    if (glimpses > 1 || (glimpses == 1 && at > 0)) {
      second.insert(second.begin() + std::max(at, 1), seen(0.5, {-0.4, 2.055}, {0.4, 2.055}, 12));
    }
    r.slam.observe(1, {}, second);
    const LineSegment whole[] = {seen(0.5, {4, -2}, {4, 1}, 60), seen(0.5, {-3, 2}, {3, 2}, 60),
                                 seen(0.5, {-4, 1}, {-4, -2}, 60)};
    r.rep = r.slam.observe(9, {}, whole);
    const auto as = r.slam.last_assignments();
    r.as.assign(as.begin(), as.end());
    return r;
  };
  const Run never = run(true, 0, 0);
  ASSERT_EQ(never.rep.added, 1);
  for (const int at : {0, 1, 2}) {
    SCOPED_TRACE(at);
    const Run replaced = run(true, 1, at);
    EXPECT_EQ(replaced.rep.matched, 2);
    EXPECT_EQ(replaced.rep.replaced, 1);
    EXPECT_EQ(replaced.rep.added, 1);
    EXPECT_EQ(replaced.rep.rejected, 0);
    EXPECT_EQ(replaced.as[1].outcome, LineSlam::Outcome::kAdded);
    const LineMap& map = replaced.slam.map();
    ASSERT_EQ(map.features.size(), 3u);
    EXPECT_EQ(map.replaced, 1u);
    EXPECT_NEAR(map.features[2].frame.y, 2.0, 1e-9);
    EXPECT_NEAR(map.features[2].length(), 6.0, 1e-9);
    EXPECT_EQ(map.features[2].observations, 1);
    const Eigen::MatrixXd p = replaced.slam.covariance();
    ASSERT_EQ(p.rows(), never.slam.covariance().rows());
    EXPECT_LT((p - never.slam.covariance()).norm(), 1e-15 * (1.0 + p.norm()));
    EXPECT_EQ(vec(replaced.slam.pose()), vec(never.slam.pose()));
  }
  const Run kept = run(false, 1, 0);
  EXPECT_EQ(kept.as[1].outcome, LineSlam::Outcome::kAmbiguous);
  EXPECT_GT(kept.as[1].mahalanobis2, 9.21);
  EXPECT_LT(kept.as[1].mahalanobis2, 27.6);
  EXPECT_EQ(kept.rep.replaced, 0);
  EXPECT_NEAR(kept.slam.map().features[0].frame.y, 2.055, 1e-9);
  const Run twice = run(true, 2, 0);  // in scans 0 and 1
  EXPECT_EQ(twice.as[1].outcome, LineSlam::Outcome::kAmbiguous);
  EXPECT_EQ(twice.rep.replaced, 0);
  EXPECT_EQ(twice.slam.map().features[0].observations, 2);
}

TEST(LineSlam, TwoGlimpsesReplacedInOneScanButNotWhereAnEstablishedFeatureIsAlsoInTheGate) {
  // Two walls glimpsed once each, both seen whole next: both glimpses replaced in one scan. Then
  // a wall known in part (seen twice) and glimpsed elsewhere 5.5 cm off: the whole wall overlaps
  // the glimpse more, but the known part is also within the ambiguity gate: ambiguous, as
  // without the rule (a new feature would duplicate the known part).
  LineSlam slam;
  slam.predict_to({});
  const LineSegment glimpses[] = {segment_between({-0.4, 2.055}, {0.4, 2.055}, 12),
                                  segment_between({3.945, -0.4}, {3.945, 0.4}, 12),
                                  segment_between({-4, 1}, {-4, -2}, 60)};
  slam.observe(0, {}, glimpses);
  const LineSegment whole[] = {segment_between({-3, 2}, {3, 2}, 60),
                               segment_between({4, -2}, {4, 1.5}, 60),
                               segment_between({-4, 1}, {-4, -2}, 60)};
  const auto rep = slam.observe(1, {}, whole);
  EXPECT_EQ(rep.replaced, 2);
  EXPECT_EQ(rep.added, 2);
  EXPECT_EQ(rep.matched, 1);
  ASSERT_EQ(slam.map().features.size(), 3u);
  EXPECT_NEAR(slam.map().features[1].frame.y, 2.0, 1e-9);
  EXPECT_NEAR(slam.map().features[2].frame.x, 4.0, 1e-9);

  LineSlam known;
  known.predict_to({});
  const LineSegment part[] = {segment_between({-3, 2.055}, {-2.2, 2.055}, 20),
                              segment_between({4, -2}, {4, 1}, 60)};
  known.observe(0, {}, part);
  known.observe(1, {}, part);
  const LineSegment glimpse[] = {segment_between({-0.4, 2.055}, {1.6, 2.055}, 30),
                                 segment_between({4, -2}, {4, 1}, 60)};
  known.observe(2, {}, glimpse);
  ASSERT_EQ(known.map().features.size(), 3u);
  const LineSegment again[] = {segment_between({-3, 2}, {3, 2}, 60),
                               segment_between({4, -2}, {4, 1}, 60)};
  const auto r2 = known.observe(3, {}, again);
  EXPECT_EQ(known.last_assignments()[0].outcome, LineSlam::Outcome::kAmbiguous);
  EXPECT_EQ(r2.replaced, 0);
  EXPECT_EQ(known.map().features.size(), 3u);
}

TEST(LineSlam, TheOtherFaceOfAWallIsAnotherFeature) {
  // The robot sees a partition's south face 2 m ahead, drives 3.5 m north (through its door) and
  // looks back at the north face, 12 cm further: inside the gate of the south face's feature
  // for the robot's uncertainty after 3.5 m. The robot is now on the other side of the line:
  // that is the other face, a new feature, and the robot is not pulled by the wall's thickness.
  auto run = [](bool sides) {
    LineSlamConfig config;
    config.faces_have_sides = sides;
    LineSlam slam(config);
    const Pose2 start{0.0, 0.0, kPi / 2};
    slam.predict_to(start);
    const LineSegment south = segment_between({2, -3}, {2, 3}, 60);
    slam.observe(0, {}, std::span(&south, 1));
    for (int i = 1; i <= 100; ++i) slam.predict_to(start * Pose2{0.035 * i, 0.0, 0.0});
    const LineSegment north = segment_between({-1.38, 3}, {-1.38, -3}, 60);
    const auto rep = slam.observe(1, {}, std::span(&north, 1));
    return std::tuple(rep, slam.last_assignments()[0], slam.pose(), slam.map().features.size());
  };
  const auto [rep, as, pose, features] = run(true);
  EXPECT_EQ(as.outcome, LineSlam::Outcome::kAdded);
  EXPECT_EQ(features, 2u);
  EXPECT_NEAR(pose.y, 3.5, 1e-9);  // the odometry's, unchanged
  const auto [any_rep, any_as, any_pose, any_features] = run(false);
  // Taken for the south face (by the recovery: nothing else in the scan passes the gate), the
  // robot pulled by most of the wall's thickness.
  EXPECT_EQ(any_as.outcome, LineSlam::Outcome::kMatched);
  EXPECT_EQ(any_features, 1u);
  EXPECT_GT(std::abs(any_pose.y - 3.5), 0.05);
}

TEST(LineSlam, RecoversFromAnOdometryExcursionBeyondTheGate) {
  // The odometry reports a straight 0.5 m while the base arced 0.1 rad (4 sigma of the model):
  // every pairing is outside the gate. The most certain one within the ambiguity gate is taken
  // first, and the rest follow; without that, the walls would be added again.
  auto run = [](double ambiguity) {
    LineSlamConfig config;
    config.ambiguity_chi2 = ambiguity;
    LineSlam slam(config);
    const Pose2 start{2.0, 2.0, 0.0};
    slam.predict_to(start);
    slam.observe(0, {}, room_segments(start));
    for (int i = 1; i <= 50; ++i) slam.predict_to(start * Pose2{0.01 * i, 0.0, 0.0});
    const Pose2 truth = start * arc_increment(0.475, 0.525, 0.5);  // the right wheel slipped less
    const auto rep = slam.observe(1, {}, room_segments(truth));
    return std::pair(rep, pose_error(slam.pose(), truth));
  };
  const auto [rep, err] = run(27.6);
  EXPECT_EQ(rep.matched, 4);
  EXPECT_EQ(rep.added, 0);
  EXPECT_LT(std::abs(err.z()), 0.002);
  EXPECT_LT(err.head<2>().norm(), 0.01);
  const auto [lost, lost_err] = run(9.21);  // the ambiguity gate no looser than the gate: off
  EXPECT_EQ(lost.matched, 0);
  EXPECT_EQ(lost.added, 4);
  EXPECT_GT(std::abs(lost_err.z()), 0.09);
}

TEST(LineSlam, MapIsAnchoredAtTheFirstScanAndCarriesTheStartsUncertainty) {
  Sim sim(room(10, 8), {2.0, 2.0, 0.0}, 31);
  LineSlam slam;
  slam.predict_to(sim.odom);
  for (int i = 0; i < 100; ++i) sim.step(slam, 0.5, 0.0, 0.01);
  const Pose2 at_scan = slam.pose();
  const Eigen::Matrix3d cov_at_scan = slam.pose_cov();
  const auto segs = sim.scan();
  slam.observe(0, {}, segs);
  // The map frame is the robot at its first scan, with the dead reckoning's uncertainty.
  EXPECT_EQ(slam.anchor().x, at_scan.x);
  EXPECT_EQ(slam.anchor().yaw, at_scan.yaw);
  EXPECT_LT((slam.anchor_cov() - cov_at_scan).norm(), 1e-15);
  EXPECT_EQ((slam.covariance().topLeftCorner<3, 3>().norm()), 0.0);
  // In the world each feature is as uncertain in angle as the start's heading and the segment.
  for (std::size_t k = 0; k < slam.map().features.size(); ++k) {
    const double var = slam.map().features[k].cov(1, 1);
    EXPECT_NEAR(var, cov_at_scan(2, 2) + sim.sigma_yaw * sim.sigma_yaw, 1e-4 * cov_at_scan(2, 2));
  }
  EXPECT_LT((slam.pose_cov() - cov_at_scan).norm(), 1e-12);
  EXPECT_LT((slam.map().path.back().cov - cov_at_scan).norm(), 1e-12);
}

TEST(LineSlam, FlippedObservationStillAssociatesAndUpdatesTheSame) {
  Sim sim(room(10, 8), {2.0, 2.0, 0.0}, 17);
  LineSlam a, b;
  a.predict_to(sim.odom);
  b.predict_to(sim.odom);
  for (int i = 0; i < 300; ++i) {
    const double v = 0.5, omega = 0.2, dt = 0.01;
    const double bl = sim.noise.wheelbase_m;
    const double l = (v - 0.5 * omega * bl) * dt, r = (v + 0.5 * omega * bl) * dt;
    sim.truth = sim.truth * arc_increment(l, r, bl);
    sim.odom = sim.odom * arc_increment(l * 1.01, r, bl);
    a.predict_to(sim.odom);
    b.predict_to(sim.odom);
    if (i % 100 != 0) continue;
    const auto segs = sim.scan();
    std::vector<LineSegment> turned = segs;
    for (LineSegment& s : turned) {
      // The same line the other way round: (alpha + pi, -r), endpoints swapped.
      s.alpha = wrap_angle(s.alpha + kPi);
      s.r = -s.r;
      s.cov(0, 1) = -s.cov(0, 1);
      s.cov(1, 0) = -s.cov(1, 0);
      std::swap(s.p0, s.p1);
    }
    a.observe(sim.scans, {}, segs);
    // From the second scan on, b sees its map's lines turned round.
    b.observe(sim.scans, {}, i == 0 ? std::span<const LineSegment>(segs) : turned);
    ++sim.scans;
    if (i == 0) continue;
    for (const auto& as : b.last_assignments()) {
      EXPECT_EQ(as.outcome, LineSlam::Outcome::kMatched) << "scan " << sim.scans;
    }
  }
  EXPECT_EQ(b.map().features.size(), 4u);
  EXPECT_NEAR(a.pose().x, b.pose().x, 1e-9);
  EXPECT_NEAR(a.pose().y, b.pose().y, 1e-9);
  EXPECT_NEAR(a.pose().yaw, b.pose().yaw, 1e-9);
  EXPECT_LT((a.covariance() - b.covariance()).norm(), 1e-12);
}

TEST(LineSlam, SurvivesEmptyZeroMotionAndDegenerateInput) {
  LineSlam slam;
  // Observe before any odometry: the start is the origin.
  EXPECT_EQ(slam.observe(0, {}, {}).observed, 0);
  slam.predict_to({0.0, 0.0, 0.0});
  slam.predict_to({0.0, 0.0, 0.0});           // zero motion
  slam.predict_to({std::nan(""), 0.0, 0.0});  // ignored
  const LineSegment wall = segment_between({-3, 2}, {3, 2}, 60);
  slam.observe(1, {}, std::span(&wall, 1));
  for (int i = 0; i < 10; ++i) slam.predict_to({0.0, 0.0, 0.0});
  LineSegment point = segment_between({1, 2}, {2, 2}, 20);
  point.p1 = point.p0;  // zero length
  LineSegment nan_alpha = wall;
  nan_alpha.alpha = std::nan("");
  LineSegment zero_cov = wall;
  zero_cov.cov.setZero();
  LineSegment negative_cov = wall;
  negative_cov.cov(0, 0) = -1.0;
  LineSegment inf_end = wall;
  inf_end.p1.x() = std::numeric_limits<double>::infinity();
  const LineSegment segs[] = {point, nan_alpha, zero_cov, negative_cov, inf_end};
  for (int k = 0; k < 3; ++k) {
    const auto rep = slam.observe(static_cast<std::uint64_t>(2 + k), {}, segs);
    EXPECT_EQ(rep.observed, 5);
    EXPECT_EQ(rep.matched + rep.added + rep.rejected, 5);
    EXPECT_EQ(rep.matched, 1);  // the zero-covariance copy of the wall
    EXPECT_GE(rep.rejected, 3);
    slam.observe(static_cast<std::uint64_t>(10 + k), {}, {});  // empty
  }
  expect_healthy(slam);
  EXPECT_TRUE(slam.pose_cov().allFinite());
  EXPECT_EQ(slam.map().path.size(), 8u);
  for (const MapFeature& f : slam.map().features) {
    EXPECT_TRUE(f.cov.allFinite());
    EXPECT_TRUE(std::isfinite(f.s0) && std::isfinite(f.s1));
  }
}

TEST(LineSlam, PredictionGrowsThePoseCovarianceAndObservationShrinksIt) {
  Sim sim(room(10, 8), {2.0, 2.0, 0.0}, 23);
  LineSlam slam;
  slam.predict_to(sim.odom);
  EXPECT_EQ(slam.pose_cov().trace(), 0.0);  // the start is certain
  sim.drive(slam, 0.0, 0.0, 1.0);
  for (int i = 0; i < 400; ++i) sim.step(slam, 0.5, 0.0, 0.01);
  const Eigen::Matrix3d before = slam.pose_cov();
  EXPECT_GT(before(2, 2), 0.0);
  // The covariance before observe() already contains the pending motion.
  const auto segs = sim.scan();
  slam.observe(1, {}, segs);
  const Eigen::Matrix3d after = slam.pose_cov();
  EXPECT_LT(after.trace(), before.trace());
  EXPECT_EQ(slam.map().path.back().cov, after);
  EXPECT_EQ(slam.map().path.back().odometry.x, sim.odom.x);
}

TEST(LineSlam, ATiltingBaseOnAStepGrowsThePoseCovarianceALevelOneDoesNot) {
  LineSlamConfig config;
  config.odometry.k_tilt_m2_per_rad = 0.03;
  LineSlam level(config), step(config), blind;  // blind: the paper's model (no step noise)
  const Eigen::Vector2d flat = Eigen::Vector2d::Zero();
  for (LineSlam* s : {&level, &step, &blind}) s->predict_to({}, flat);
  for (int i = 1; i <= 100; ++i) {
    const Pose2 odom{0.002 * i, 0.0, 0.0};
    // Up a 12 cm step over 20 cm: the pitch rises to 0.24 rad and falls back.
    const double pitch = 0.24 * std::sin(std::numbers::pi * i / 100.0);
    level.predict_to(odom, {1e-4 * ((i % 2 == 0) ? 1.0 : -1.0), 0.0});  // noise in the band
    step.predict_to(odom, {-pitch, 0.0});
    blind.predict_to(odom, {-pitch, 0.0});
  }
  const double level_var = level.pose_cov()(2, 2);
  EXPECT_NEAR(blind.pose_cov()(2, 2), level_var, 1e-15);
  // Counted: 2 x 0.24 rad less the band three times; per wheel 0.03 m^2/rad, heading 2/b^2.
  const double counted = 2 * 0.24 - 3 * config.odometry.tilt_deadband_rad;
  EXPECT_NEAR(step.pose_cov()(2, 2) - level_var, 2 * 0.03 * counted / 0.25, 1e-3);
  // A tilt that is not finite (no inclinometer, a bad sample) counts nothing and does not
  // spoil the reference; unknown at first, the first measured tilt (on a slope) is the
  // reference, not a change.
  const double inf = std::numeric_limits<double>::infinity();
  LineSlam unknown(config);
  unknown.predict_to({});                                     // unknown
  unknown.predict_to({0.05, 0.0, 0.0}, {-0.1, 0.0});          // the first measured: on a slope
  unknown.predict_to({0.10, 0.0, 0.0}, {inf, 0.0});           // a bad sample
  unknown.predict_to({0.15, 0.0, 0.0}, {std::nan(""), 0.0});  // none
  unknown.predict_to({0.20, 0.0, 0.0}, {-0.1, 0.0});          // still on the slope
  LineSlam plain(config);
  for (int i = 0; i <= 4; ++i) plain.predict_to({0.05 * i, 0.0, 0.0});
  ASSERT_TRUE(unknown.pose_cov().allFinite());
  EXPECT_NEAR((unknown.pose_cov() - plain.pose_cov()).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace yawscan::core::map2d
