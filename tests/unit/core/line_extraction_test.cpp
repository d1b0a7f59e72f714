// Line fitting and extraction (paper 001 §III-C): exact and noisy fits with a consistent
// covariance, walls of synthetic scans found with the right lines and endpoints, the circular
// seam, door gaps, clutter, obtuse corners, collinear fusion, angle wrap and degenerate input.
#include "yawscan/core/map2d/line_extraction.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace yawscan::core::map2d {
namespace {

using Eigen::Matrix2d;
using Eigen::Vector2d;

constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Synthetic scans: rays from the origin against wall segments; noise in range, bearing and an
// isotropic term, as the virtual scan models it; each point carries that covariance.

struct Wall {
  Vector2d a, b;
};

struct Noise {
  double range_m = 0.015;
  double bearing_rad = 0.004;
  double iso_m = 0.01;
  bool apply = true;  // false: exact points with the nominal covariances
};

Matrix2d polar_cov(double range, double bearing, const Noise& nz) {
  const double c = std::cos(bearing), s = std::sin(bearing);
  Matrix2d rot;
  rot << c, -s, s, c;
  const double sr = nz.range_m, sb = range * nz.bearing_rad;
  return rot * Eigen::Vector2d(sr * sr, sb * sb).asDiagonal() * rot.transpose() +
         Matrix2d::Identity() * nz.iso_m * nz.iso_m;
}

// The nearest hit of the ray from the origin along `bearing` (range; nullopt: none).
std::optional<double> cast(const std::vector<Wall>& walls, double bearing) {
  const Vector2d d(std::cos(bearing), std::sin(bearing));
  double best = std::numeric_limits<double>::infinity();
  for (const Wall& w : walls) {
    const Vector2d e = w.b - w.a;
    const double den = d.x() * (-e.y()) - d.y() * (-e.x());
    if (std::abs(den) < 1e-12) continue;
    // t d = a + s e  ->  [d, -e] (t, s) = a
    const double t = (w.a.x() * (-e.y()) - w.a.y() * (-e.x())) / den;
    const double s = (d.x() * w.a.y() - d.y() * w.a.x()) / den;
    if (t > 1e-9 && s >= 0.0 && s <= 1.0) best = std::min(best, t);
  }
  if (!std::isfinite(best)) return std::nullopt;
  return best;
}

// `beams` rays from `first` in steps of `step`; bearings wrapped and the points sorted by them.
std::vector<ScanPoint2> scan(const std::vector<Wall>& walls, int beams, double first, double step,
                             const Noise& nz, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<ScanPoint2> out;
  for (int i = 0; i < beams; ++i) {
    const double b = wrap_angle(first + step * i);
    const auto range = cast(walls, b);
    if (!range) continue;
    double rr = *range, bb = b;
    Vector2d iso = Vector2d::Zero();
    if (nz.apply) {
      rr += nz.range_m * g(rng);
      bb += nz.bearing_rad * g(rng);
      iso = nz.iso_m * Vector2d(g(rng), g(rng));
    }
    ScanPoint2 p;
    p.p = rr * Vector2d(std::cos(bb), std::sin(bb)) + iso;
    p.cov = polar_cov(*range, b, nz);
    p.bearing = std::atan2(p.p.y(), p.p.x());
    out.push_back(p);
  }
  std::sort(out.begin(), out.end(),
            [](const ScanPoint2& a, const ScanPoint2& b) { return a.bearing < b.bearing; });
  return out;
}

std::vector<ScanPoint2> full_scan(const std::vector<Wall>& walls, int beams, const Noise& nz,
                                  std::uint32_t seed) {
  const double step = 2.0 * kPi / beams;
  return scan(walls, beams, -kPi + step, step, nz, seed);
}

// An axis-aligned box [x0, x1] x [y0, y1] as four walls, counter-clockwise.
std::vector<Wall> box(double x0, double y0, double x1, double y1) {
  return {{{x0, y0}, {x1, y0}}, {{x1, y0}, {x1, y1}}, {{x1, y1}, {x0, y1}}, {{x0, y1}, {x0, y0}}};
}

// The Hessian (alpha, r >= 0) of the infinite line through a and b.
std::pair<double, double> hessian(const Vector2d& a, const Vector2d& b) {
  const Vector2d e = (b - a).normalized();
  Vector2d n(e.y(), -e.x());
  double r = n.dot(a);
  if (r < 0) {
    n = -n;
    r = -r;
  }
  return {std::atan2(n.y(), n.x()), r};
}

// The segments, one a line, for failure messages.
std::string describe(const std::vector<LineSegment>& segs) {
  std::ostringstream o;
  for (const LineSegment& s : segs) {
    o << "\n  alpha " << s.alpha << " r " << s.r << " (" << s.p0.transpose() << ") -> ("
      << s.p1.transpose() << ") points " << s.points << " sigma " << std::sqrt(s.cov(0, 0)) << " "
      << std::sqrt(s.cov(1, 1));
  }
  return o.str();
}

bool same_line(const LineSegment& s, double alpha, double r, double tol_rad, double tol_m) {
  return std::abs(wrap_angle(s.alpha - alpha)) < tol_rad && std::abs(s.r - r) < tol_m;
}

// The segments lying on the infinite line through wall w.
std::vector<LineSegment> on_wall(const std::vector<LineSegment>& segs, const Wall& w,
                                 double tol_rad = 0.03, double tol_m = 0.03) {
  const auto [alpha, r] = hessian(w.a, w.b);
  std::vector<LineSegment> out;
  for (const LineSegment& s : segs) {
    if (same_line(s, alpha, r, tol_rad, tol_m)) out.push_back(s);
  }
  return out;
}

double nees(const LineFit& f, double alpha, double r) {
  const Vector2d e(wrap_angle(f.alpha - alpha), f.r - r);
  return e.dot(f.cov.inverse() * e);
}

// Points on the line (alpha, r) at along-line positions t, with anisotropic covariances;
// noise drawn from each covariance when rng is given.
std::vector<ScanPoint2> line_points(double alpha, double r, const std::vector<double>& t,
                                    std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Vector2d n(std::cos(alpha), std::sin(alpha)), along(-std::sin(alpha), std::cos(alpha));
  std::vector<ScanPoint2> out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    ScanPoint2 p;
    p.p = r * n + t[i] * along;
    const double range = p.p.norm(), bearing = std::atan2(p.p.y(), p.p.x());
    // Noise that grows with range and differs along/across the beam (as a scanner's does).
    p.cov = polar_cov(range, bearing, Noise{0.02, 0.005, 0.003 * static_cast<double>(i % 3)});
    if (rng) {
      const Matrix2d l = p.cov.llt().matrixL();
      p.p += l * Vector2d(g(*rng), g(*rng));
    }
    p.bearing = std::atan2(p.p.y(), p.p.x());
    out.push_back(p);
  }
  return out;
}

std::vector<double> spaced(double t0, double t1, int count) {
  std::vector<double> t;
  for (int i = 0; i < count; ++i) t.push_back(t0 + (t1 - t0) * i / (count - 1));
  return t;
}

bool finite(const LineFit& f) {
  return std::isfinite(f.alpha) && std::isfinite(f.r) && f.cov.allFinite() &&
         std::isfinite(f.chi2) && f.p0.allFinite() && f.p1.allFinite();
}

// ---------------------------------------------------------------------------------------------
// fit_line

TEST(LineFit, NoiselessPointsAreFittedExactly) {
  const auto pts = line_points(0.7, 2.5, spaced(-1.2, 1.5, 25), nullptr);
  const LineFit f = fit_line(pts);
  ASSERT_TRUE(f.valid);
  EXPECT_EQ(f.points, 25);
  EXPECT_NEAR(f.alpha, 0.7, 1e-12);
  EXPECT_NEAR(f.r, 2.5, 1e-12);
  EXPECT_LT(f.chi2, 1e-18);
  // The endpoints are the extreme points (already on the line), p0 at the smaller bearing.
  EXPECT_LT((f.p0 - pts.front().p).norm(), 1e-12);
  EXPECT_LT((f.p1 - pts.back().p).norm(), 1e-12);
  EXPECT_GT(f.cov(0, 0), 0.0);
  EXPECT_GT(f.cov(1, 1), 0.0);
  EXPECT_GT(f.cov.determinant(), 0.0);
}

TEST(LineFit, NoisyFitIsWithinItsSigmasAndTheCovarianceIsConsistent) {
  // 500 fixed-seed trials: the mean NEES of (alpha, r) against the truth is chi2(2)'s mean 2
  // (its standard error over 500 trials is 0.09), and chi2 / dof averages 1.
  std::mt19937 rng(20240611);
  const double alpha = -2.2, r = 3.1;
  const auto t = spaced(-1.0, 2.0, 30);
  double nees_sum = 0.0, chi2_dof_sum = 0.0, worst = 0.0;
  constexpr int kTrials = 500;
  for (int k = 0; k < kTrials; ++k) {
    const LineFit f = fit_line(line_points(alpha, r, t, &rng));
    ASSERT_TRUE(f.valid);
    const double e = nees(f, alpha, r);
    nees_sum += e;
    worst = std::max(worst, e);
    chi2_dof_sum += f.chi2_per_dof();
  }
  EXPECT_NEAR(nees_sum / kTrials, 2.0, 0.25);
  EXPECT_NEAR(chi2_dof_sum / kTrials, 1.0, 0.05);
  EXPECT_LT(worst, 25.0);  // chi2(2) exceeds 25 with probability 4e-6

  // One fit against its own sigmas.
  const LineFit f = fit_line(line_points(alpha, r, t, &rng));
  EXPECT_LT(std::abs(wrap_angle(f.alpha - alpha)), 4.0 * std::sqrt(f.cov(0, 0)));
  EXPECT_LT(std::abs(f.r - r), 4.0 * std::sqrt(f.cov(1, 1)));
  EXPECT_LT(std::sqrt(f.cov(0, 0)), 0.02);  // 30 points over 3 m at ~2 cm: well determined
}

TEST(LineFit, WeightsFollowTheCovarianceProjectedOnTheNormal) {
  // Points on y = 1, all with the same trace: most tight across the line (1 mm) and loose along
  // it (10 cm), two the other way round and pulled off the line. Weighted by their trace the two
  // would shift the fit by 1.8 cm and tilt it by 0.11 rad; weighted by their variance across the
  // line they barely move it.
  auto pts = line_points(kPi / 2, 1.0, spaced(-1.0, 1.0, 11), nullptr);
  for (auto& p : pts) p.cov << 1e-2, 0.0, 0.0, 1e-6;
  pts[2].cov << 1e-6, 0.0, 0.0, 1e-2;
  pts[8].cov << 1e-6, 0.0, 0.0, 1e-2;
  pts[2].p.y() += 0.5;
  pts[8].p.y() -= 0.3;
  const LineFit f = fit_line(pts);
  ASSERT_TRUE(f.valid);
  EXPECT_NEAR(f.alpha, kPi / 2, 1e-4);
  EXPECT_NEAR(f.r, 1.0, 1e-4);
  // chi2 is theirs: (0.5^2 + 0.3^2) / 0.01.
  EXPECT_NEAR(f.chi2, 34.0, 0.1);
}

TEST(LineFit, DegenerateInputIsInvalidAndNeverNaN) {
  std::vector<ScanPoint2> pts;
  for (std::size_t n : {0u, 1u}) {
    pts.resize(n);
    const LineFit f = fit_line(pts);
    EXPECT_FALSE(f.valid) << n;
    EXPECT_TRUE(finite(f)) << n;
  }
  pts.assign(6, ScanPoint2{});
  for (auto& p : pts) p.p = {2.0, -1.0};  // all at one place
  LineFit f = fit_line(pts);
  EXPECT_FALSE(f.valid);
  EXPECT_TRUE(finite(f));
  EXPECT_EQ(f.cov(0, 0), kInvalidLineVariance);

  pts[3].p.x() = std::numeric_limits<double>::quiet_NaN();
  f = fit_line(pts);
  EXPECT_FALSE(f.valid);
  EXPECT_TRUE(finite(f));

  // Two distinct points: an exact line.
  pts.assign(2, ScanPoint2{});
  pts[0].p = {1.0, 1.0};
  pts[1].p = {1.0, 3.0};
  f = fit_line(pts);
  ASSERT_TRUE(f.valid);
  EXPECT_NEAR(f.alpha, 0.0, 1e-12);
  EXPECT_NEAR(f.r, 1.0, 1e-12);
  EXPECT_NEAR(f.chi2, 0.0, 1e-18);
  EXPECT_TRUE(finite(f));
}

TEST(LineFit, AlphaIsWrappedAndRNonNegativeNearPiAndThroughTheOrigin) {
  // x = -3: alpha = pi (either side of the wrap is the same angle).
  for (const double tilt : {-1e-4, 0.0, 1e-4}) {
    const auto pts = line_points(kPi + tilt, 3.0, spaced(-2.0, 2.0, 15), nullptr);
    const LineFit f = fit_line(pts);
    ASSERT_TRUE(f.valid);
    EXPECT_GT(f.alpha, -kPi);
    EXPECT_LE(f.alpha, kPi);
    EXPECT_NEAR(wrap_angle(f.alpha - kPi - tilt), 0.0, 1e-10);
    EXPECT_NEAR(f.r, 3.0, 1e-10);
  }
  // Lines through (or next to) the origin: r >= 0, and the normal may come out either way.
  std::mt19937 rng(5);
  for (const double r : {0.0, 1e-3}) {
    for (int k = 0; k < 20; ++k) {
      const LineFit f = fit_line(line_points(0.3, r, spaced(1.0, 4.0, 20), &rng));
      ASSERT_TRUE(f.valid);
      EXPECT_GE(f.r, 0.0);
      EXPECT_TRUE(finite(f));
      // Same line as (0.3, r) up to the flip (alpha + pi, -r).
      const double direct = std::abs(wrap_angle(f.alpha - 0.3));
      const double flipped = std::abs(wrap_angle(f.alpha - 0.3 - kPi));
      EXPECT_LT(std::min(direct, flipped), 0.05);
      EXPECT_LT(line_mahalanobis2(f.alpha, f.r, f.cov, 0.3, r, Matrix2d::Zero()), 25.0);
    }
  }
}

TEST(LineFit, MahalanobisDistanceWrapsTheAngleAndAllowsTheSignFlip) {
  const Matrix2d cov = Eigen::Vector2d(1e-4, 1e-4).asDiagonal();  // 0.01 rad, 0.01 m
  // Either side of the wrap.
  EXPECT_NEAR(line_mahalanobis2(kPi - 0.005, 3.0, cov, -kPi + 0.005, 3.0, cov), 0.5, 1e-9);
  // Near the origin: (pi/2, 0.004) and (-pi/2, 0.002) are one line (y = 0.004 vs y = -0.002
  // written as (pi/2, -0.002)): the r difference is 0.006.
  EXPECT_NEAR(line_mahalanobis2(kPi / 2, 0.004, cov, -kPi / 2, 0.002, cov), 0.18, 1e-9);
  // Far apart stays far apart.
  EXPECT_GT(line_mahalanobis2(0.0, 3.0, cov, kPi, 3.0, cov), 1e4);
  EXPECT_GT(line_mahalanobis2(0.0, 3.0, cov, 0.1, 3.0, cov), 40.0);
  // The flipped cross term: b's correlation changes sign with its r.
  Matrix2d cb;
  cb << 1e-4, 0.9e-4, 0.9e-4, 1e-4;
  Matrix2d cb_flipped = cb;
  cb_flipped(0, 1) = cb_flipped(1, 0) = -0.9e-4;
  const double plain = line_mahalanobis2(0.01, 0.0, cov, 0.0, 0.01, cb);
  const double flip = line_mahalanobis2(0.01, 0.0, cov, kPi, -0.01, cb_flipped);  // b flipped
  EXPECT_GT(plain, 0.5);
  EXPECT_NEAR(flip, plain, 1e-9 * plain);
  // Singular summed covariance: infinite, never NaN.
  EXPECT_EQ(line_mahalanobis2(0.0, 1.0, Matrix2d::Zero(), 0.0, 1.0, Matrix2d::Zero()),
            std::numeric_limits<double>::infinity());
}

// ---------------------------------------------------------------------------------------------
// extract_lines

TEST(LineExtraction, SquareRoomGivesItsFourWallsWithTheirCornersAsEndpoints) {
  // A 6 m x 6 m room, the robot off its centre; the x = -2.6 wall crosses bearing +-pi.
  const auto walls = box(-2.6, -3.3, 3.4, 2.7);
  for (const int beams : {360, 720}) {
    const auto pts = full_scan(walls, beams, Noise{}, 11);
    const auto segs = extract_lines(pts);
    ASSERT_EQ(segs.size(), 4u) << beams << describe(segs);
    for (const Wall& w : walls) {
      const auto on = on_wall(segs, w);
      ASSERT_EQ(on.size(), 1u) << beams;
      const LineSegment& s = on[0];
      const auto [alpha, r] = hessian(w.a, w.b);
      const Vector2d e(wrap_angle(s.alpha - alpha), s.r - r);
      EXPECT_LT(e.dot(s.cov.inverse() * e), 16.0) << beams;
      // Counter-clockwise walls are met from a to b in bearing order; the corners within the
      // scan's spacing there (~4 cm at 4.5 m for 720 beams) and its noise.
      EXPECT_LT((s.p0 - w.a).norm(), 0.12) << beams << " " << s.p0.transpose();
      EXPECT_LT((s.p1 - w.b).norm(), 0.12) << beams << " " << s.p1.transpose();
      EXPECT_GT(s.points, beams / 4 - 40) << beams;
    }
  }
}

TEST(LineExtraction, SegmentsCountTheirObjectPoints) {
  const auto walls = box(-2.6, -3.3, 3.4, 2.7);
  auto pts = full_scan(walls, 360, Noise{}, 11);
  // The points on the wall y = 2.7 are an object's.
  int marked = 0;
  for (ScanPoint2& p : pts) {
    p.object = std::abs(p.p.y() - 2.7) < 0.05 && std::abs(p.p.x()) < 2.5;
    marked += p.object ? 1 : 0;
  }
  ASSERT_GT(marked, 40);
  const auto segs = extract_lines(pts);
  ASSERT_EQ(segs.size(), 4u) << describe(segs);
  int on_object = 0;
  for (const LineSegment& s : segs) {
    if (std::abs(s.p0.y() - 2.7) < 0.1 && std::abs(s.p1.y() - 2.7) < 0.1) {
      ++on_object;
      EXPECT_GE(s.object_points, marked - 4);  // a few may lie past the trimmed ends
      EXPECT_LE(s.object_points, s.points);
      EXPECT_GT(2 * s.object_points, s.points);
    } else {
      EXPECT_EQ(s.object_points, 0);
    }
  }
  EXPECT_EQ(on_object, 1);
}

TEST(LineExtraction, NoiselessRoomGivesExactLines) {
  // Exact points, with covariances of 1 mm and with the scanner's (~2 cm): in the latter the
  // point just past a corner is within noise of the wall it does not belong to and may be in both
  // walls' groups; it stays with the one it fits exactly, so both lines are exact.
  const auto walls = box(-2.6, -3.3, 3.4, 2.7);
  const Noise tight{0.001, 1e-4, 0.001, false};
  Noise nominal;
  nominal.apply = false;
  for (const auto& [nz, beams] : {std::pair{tight, 720}, {nominal, 720}, {nominal, 360}}) {
    const auto segs = extract_lines(full_scan(walls, beams, nz, 1));
    ASSERT_EQ(segs.size(), 4u) << beams << describe(segs);
    for (const Wall& w : walls) {
      const auto on = on_wall(segs, w, 1e-9, 1e-9);
      ASSERT_EQ(on.size(), 1u) << beams << describe(segs);
      EXPECT_LT((on[0].p0 - w.a).norm(), 0.05) << beams;
      EXPECT_LT((on[0].p1 - w.b).norm(), 0.05) << beams;
    }
  }
}

TEST(LineExtraction, ObtuseCornersTooFlatForTheWindowsAreSplitByTheRefit) {
  // An octagonal room: at 135 deg corners every 7-point window is line-like at this noise, so
  // the one group all round the scan is split where two lines fit best, recursively. Near a
  // corner this flat the best split is only weakly defined: it can land up to ~5 points (3.5 cm
  // apart at 4 m) either side, and which one wins differs between x86-64 and aarch64 (fused
  // multiply-adds), so the endpoints are held to 0.2 m, not to the few cm of a square corner.
  std::vector<Wall> walls;
  const Vector2d c(0.3, -0.2);
  for (int i = 0; i < 8; ++i) {
    const double a0 = kPi / 8 + i * kPi / 4, a1 = a0 + kPi / 4;
    walls.push_back({c + 4.0 * Vector2d(std::cos(a0), std::sin(a0)),
                     c + 4.0 * Vector2d(std::cos(a1), std::sin(a1))});
  }
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const auto segs = extract_lines(full_scan(walls, 720, Noise{}, seed));
    ASSERT_EQ(segs.size(), 8u) << seed << describe(segs);
    for (const Wall& w : walls) {
      const auto on = on_wall(segs, w);
      ASSERT_EQ(on.size(), 1u) << seed << describe(segs);
      EXPECT_LT((on[0].p0 - w.a).norm(), 0.2) << seed << describe(on);
      EXPECT_LT((on[0].p1 - w.b).norm(), 0.2) << seed << describe(on);
    }
  }
}

TEST(LineExtraction, ExtractedWallsHaveConsistentCovariancesAndCornerEndpoints) {
  // Over 100 fixed-seed scans of the room: the mean NEES of the four walls' (alpha, r) is near 2,
  // and the endpoints are within 3 cm of the corners on average (the points around a corner go to
  // the wall they fit best, but both walls' extents reach them).
  const auto walls = box(-2.6, -3.3, 3.4, 2.7);
  double sum = 0.0, endpoint_error = 0.0;
  int count = 0;
  for (std::uint32_t seed = 100; seed < 200; ++seed) {
    const auto segs = extract_lines(full_scan(walls, 720, Noise{}, seed));
    for (const Wall& w : walls) {
      const auto on = on_wall(segs, w);
      ASSERT_EQ(on.size(), 1u) << seed << describe(segs);
      const auto [alpha, r] = hessian(w.a, w.b);
      const Vector2d e(wrap_angle(on[0].alpha - alpha), on[0].r - r);
      sum += e.dot(on[0].cov.inverse() * e);
      endpoint_error += (on[0].p0 - w.a).norm() + (on[0].p1 - w.b).norm();
      ++count;
    }
  }
  EXPECT_NEAR(sum / count, 2.0, 0.3);
  EXPECT_LT(endpoint_error / (2 * count), 0.03);
}

TEST(LineExtraction, CircularSeamJoinsAWallCrossingBearingPi) {
  // A wall at x = -3 seen from y = -2 .. 2, straddling the seam between the scan's last and first
  // points; nothing else in view but a wall ahead.
  const std::vector<Wall> walls{{{-3.0, 2.0}, {-3.0, -2.0}}, {{3.0, -2.0}, {3.0, 2.0}}};
  const auto pts = full_scan(walls, 720, Noise{}, 3);
  ASSERT_GT(pts.front().p.x(), -3.2);
  ASSERT_LT(pts.front().p.x(), -2.8);  // the first point is on the wall behind

  LineExtractionConfig no_fusion;
  no_fusion.fusion_chi2 = 0.0;  // the seam alone must join it
  const auto segs = extract_lines(pts, no_fusion);
  const auto behind = on_wall(segs, walls[0]);
  ASSERT_EQ(behind.size(), 1u);
  EXPECT_NEAR(std::abs(behind[0].alpha), kPi, 0.02);
  EXPECT_GT(behind[0].alpha, -kPi);
  EXPECT_LE(behind[0].alpha, kPi);
  EXPECT_LT((behind[0].p0 - Vector2d(-3.0, 2.0)).norm(), 0.1);   // bearing ~ +146 deg ...
  EXPECT_LT((behind[0].p1 - Vector2d(-3.0, -2.0)).norm(), 0.1);  // ... through pi to -146 deg
  EXPECT_EQ(on_wall(segs, walls[1]).size(), 1u);

  // As a fan (circular = false) the two halves stay apart without fusion ...
  no_fusion.circular = false;
  EXPECT_EQ(on_wall(extract_lines(pts, no_fusion), walls[0]).size(), 2u);
  // ... and fusion joins them.
  LineExtractionConfig fan;
  fan.circular = false;
  const auto fused = on_wall(extract_lines(pts, fan), walls[0]);
  ASSERT_EQ(fused.size(), 1u);
  EXPECT_LT((fused[0].p0 - Vector2d(-3.0, 2.0)).norm(), 0.1);
  EXPECT_LT((fused[0].p1 - Vector2d(-3.0, -2.0)).norm(), 0.1);
}

TEST(LineExtraction, ADoorwayKeepsAWallInTwoSegments) {
  // A room whose y = 3 wall has a 0.9 m doorway (x 0.5 .. 1.4) onto a corridor wall at y = 5.
  std::vector<Wall> walls{{{-4.0, -3.0}, {4.0, -3.0}}, {{4.0, -3.0}, {4.0, 3.0}},
                          {{4.0, 3.0}, {1.4, 3.0}},    {{0.5, 3.0}, {-4.0, 3.0}},
                          {{-4.0, 3.0}, {-4.0, -3.0}}, {{6.0, 5.0}, {-6.0, 5.0}}};
  const auto pts = full_scan(walls, 720, Noise{}, 21);
  const auto segs = extract_lines(pts);
  const auto top = on_wall(segs, walls[2]);
  ASSERT_EQ(top.size(), 2u);
  // In bearing order: the right part (4 .. 1.4) first, then the left one (0.5 .. -4).
  EXPECT_LT((top[0].p0 - Vector2d(4.0, 3.0)).norm(), 0.12);
  EXPECT_LT((top[0].p1 - Vector2d(1.4, 3.0)).norm(), 0.1);
  EXPECT_LT((top[1].p0 - Vector2d(0.5, 3.0)).norm(), 0.1);
  EXPECT_LT((top[1].p1 - Vector2d(-4.0, 3.0)).norm(), 0.12);

  // Allowing any gap, fusion makes it one wall across the door.
  LineExtractionConfig any_gap;
  any_gap.fusion_max_gap_m = -1.0;
  const auto one = on_wall(extract_lines(pts, any_gap), walls[2]);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_LT((one[0].p0 - Vector2d(4.0, 3.0)).norm(), 0.12);
  EXPECT_LT((one[0].p1 - Vector2d(-4.0, 3.0)).norm(), 0.12);

  // With nothing behind the door (no returns through it) the points either side of it are
  // neighbours in the scan and collinear: only the gap test keeps the windows from bridging it.
  walls.pop_back();
  LineExtractionConfig bridge_any = any_gap;  // and fusion would join any gap
  const auto open =
      on_wall(extract_lines(full_scan(walls, 720, Noise{}, 22), bridge_any), walls[2]);
  ASSERT_EQ(open.size(), 1u);  // one line, but ...
  LineExtractionConfig defaults;
  const auto parts = on_wall(extract_lines(full_scan(walls, 720, Noise{}, 22), defaults), walls[2]);
  ASSERT_EQ(parts.size(), 2u);  // ... by default two segments, the door between them
  EXPECT_LT((parts[0].p1 - Vector2d(1.4, 3.0)).norm(), 0.1);
  EXPECT_LT((parts[1].p0 - Vector2d(0.5, 3.0)).norm(), 0.1);
}

TEST(LineExtraction, ClutterMakesNoLongSpuriousSegments) {
  // The room with a 0.3 m box 1 m in front of its x = 3.4 wall, a 0.25 m post, and a run of
  // random ranges (a person's legs, a plant) in front of the y = -3.3 wall.
  auto walls = box(-2.6, -3.3, 3.4, 2.7);
  const std::vector<Wall> room = walls;
  for (const auto& w : box(2.1, 0.2, 2.4, 0.5)) walls.push_back(w);
  for (const auto& w : box(-1.5, 1.0, -1.25, 1.25)) walls.push_back(w);
  auto pts = full_scan(walls, 720, Noise{}, 31);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> range(0.6, 2.5);
  for (auto& p : pts) {
    if (p.bearing > -1.9 && p.bearing < -1.6) {
      const double r = range(rng);
      p.p = r * Vector2d(std::cos(p.bearing), std::sin(p.bearing));
      p.cov = polar_cov(r, p.bearing, Noise{});
    }
  }
  const auto segs = extract_lines(pts);
  for (const LineSegment& s : segs) {
    bool on_room = false;
    for (const Wall& w : room) {
      if (on_wall({s}, w).empty()) continue;
      on_room = true;
      // It lies within the wall's extent.
      const Vector2d e = (w.b - w.a).normalized();
      const double len = (w.b - w.a).norm();
      for (const Vector2d& p : {s.p0, s.p1}) {
        const double t = e.dot(p - w.a);
        EXPECT_GT(t, -0.1);
        EXPECT_LT(t, len + 0.1);
      }
    }
    // Off the room's walls only the box's or the post's faces (0.3 m, 0.25 m) could be lines,
    // and they are under min_length.
    EXPECT_TRUE(on_room) << s.alpha << " " << s.r << " " << s.p0.transpose() << " -> "
                         << s.p1.transpose();
  }
  // The walls are still there: the occluded ones in pieces, the others whole.
  EXPECT_EQ(on_wall(segs, room[2]).size(), 1u);  // y = 2.7, the post is in front of it
  EXPECT_GE(on_wall(segs, room[1]).size(), 1u);  // x = 3.4 behind the box
  EXPECT_EQ(on_wall(segs, room[3]).size(), 1u);
  EXPECT_GE(on_wall(segs, room[0]).size(), 1u);  // y = -3.3 behind the clutter
}

TEST(LineExtraction, CollinearFusionMergesTheHalvesOfAWall) {
  // A corridor fan (180 deg, 361 beams) whose left wall has a 2-beam dent (a pipe, 0.2 m
  // proud): the windows over it are not line-like, so the wall is found as two groups.
  const std::vector<Wall> walls{{{-1.0, -1.5}, {8.0, -1.5}}, {{8.0, 1.5}, {-1.0, 1.5}}};
  const double step = kPi / 360.0;
  auto pts = scan(walls, 361, -kPi / 2, step, Noise{}, 8);
  std::size_t dented = 0;
  for (auto& p : pts) {
    if (p.p.y() > 0 && p.p.x() > 2.0 && p.p.x() < 2.06) {
      p.p.y() -= 0.2;
      ++dented;
    }
  }
  ASSERT_GE(dented, 1u);
  LineExtractionConfig fan;
  fan.circular = false;
  LineExtractionConfig no_fusion = fan;
  no_fusion.fusion_chi2 = 0.0;
  const auto apart = extract_lines(pts, no_fusion);
  ASSERT_EQ(on_wall(apart, walls[1]).size(), 2u) << describe(apart);
  const auto fused = on_wall(extract_lines(pts, fan), walls[1]);
  ASSERT_EQ(fused.size(), 1u);
  EXPECT_LT((fused[0].p0 - Vector2d(8.0, 1.5)).norm(), 0.3);  // grazing: sparse far out
  EXPECT_LT((fused[0].p1 - Vector2d(0.0, 1.5)).norm(), 0.1);  // the fan ends at bearing 90 deg
  EXPECT_EQ(on_wall(extract_lines(pts, fan), walls[0]).size(), 1u);
}

TEST(LineExtraction, FanScanOfACorridorGivesBothWalls) {
  const std::vector<Wall> walls{
      {{-0.5, -1.2}, {12.0, -1.2}}, {{12.0, -1.2}, {12.0, 1.3}}, {{12.0, 1.3}, {-0.5, 1.3}}};
  LineExtractionConfig fan;
  fan.circular = false;
  for (const int beams : {181, 361}) {
    const auto segs =
        extract_lines(scan(walls, beams, -kPi / 2, kPi / (beams - 1), Noise{}, 9), fan);
    for (const Wall& w : walls) EXPECT_EQ(on_wall(segs, w).size(), 1u) << beams;
    EXPECT_EQ(segs.size(), 3u) << beams;
  }
}

TEST(LineExtraction, EndpointsAreInBearingOrder) {
  const auto segs = extract_lines(full_scan(box(-2.6, -3.3, 3.4, 2.7), 720, Noise{}, 12));
  ASSERT_FALSE(segs.empty());
  for (const LineSegment& s : segs) {
    EXPECT_GT(s.p0.x() * s.p1.y() - s.p0.y() * s.p1.x(), 0.0);  // p0 -> p1 counter-clockwise
    EXPECT_GE(s.r, 0.0);
  }
  for (std::size_t i = 1; i < segs.size(); ++i) {
    EXPECT_LT(std::atan2(segs[i - 1].p0.y(), segs[i - 1].p0.x()),
              std::atan2(segs[i].p0.y(), segs[i].p0.x()));
  }
}

TEST(LineExtraction, DegenerateInputGivesNoSegments) {
  std::vector<ScanPoint2> pts;
  for (std::size_t n : {0u, 1u, 2u, 6u}) {
    pts.assign(n, ScanPoint2{});
    for (std::size_t i = 0; i < n; ++i) pts[i].p = {1.0, 0.1 * static_cast<double>(i)};
    EXPECT_TRUE(extract_lines(pts).empty()) << n;
  }
  pts.assign(200, ScanPoint2{});  // all identical
  for (auto& p : pts) p.p = {1.5, 0.5};
  EXPECT_TRUE(extract_lines(pts).empty());
  LineExtractionConfig fan;
  fan.circular = false;
  EXPECT_TRUE(extract_lines(pts, fan).empty());

  // Non-finite points are skipped; what is left still gives the wall, never a NaN.
  const std::vector<Wall> walls{{{2.0, -3.0}, {2.0, 3.0}}};
  auto wall = scan(walls, 181, -kPi / 2, kPi / 180, Noise{}, 2);
  wall[40].p.x() = std::numeric_limits<double>::quiet_NaN();
  wall[41].cov(0, 0) = std::numeric_limits<double>::infinity();
  const auto segs = extract_lines(wall, fan);
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_TRUE(std::isfinite(segs[0].alpha) && std::isfinite(segs[0].r) && segs[0].cov.allFinite());
  EXPECT_TRUE(segs[0].p0.allFinite() && segs[0].p1.allFinite());

  // A window below 3 is raised to 3; min_points and min_length drop what is small.
  LineExtractionConfig tiny = fan;
  tiny.window = 1;
  EXPECT_EQ(extract_lines(wall, tiny).size(), 1u);
  LineExtractionConfig strict = fan;
  strict.min_length_m = 100.0;
  EXPECT_TRUE(extract_lines(wall, strict).empty());
}

}  // namespace
}  // namespace yawscan::core::map2d
