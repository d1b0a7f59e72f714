// Line extraction from a 2D scan (paper 001 §III-C, its ref. [12]: Arras' sliding-window method):
// weighted total-least-squares line fits with a first-order (alpha, r) covariance, a window of
// n_w points slid along the scan, consecutive line-like windows grouped into segments (refitted,
// split where they are not one line, end points trimmed), and collinear segments fused by
// agglomerative (NNSF-like) clustering on a Mahalanobis distance matrix. Pure; docs/map2d.md
// "Line extraction" has the algorithm, its parameters and measured behaviour.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "yawscan/core/map2d/types.hpp"

namespace yawscan::core::map2d {

// A line fitted to points: the Hessian form x cos(alpha) + y sin(alpha) = r, r >= 0, alpha in
// (-pi, pi], with the 2x2 covariance of (alpha, r).
struct LineFit {
  double alpha = 0.0;
  double r = 0.0;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
  double chi2 = 0.0;  // sum of d_i^2 / (n^T C_i n), d_i the perpendicular residual
  int points = 0;     // points used
  // The extreme points projected onto the line, p0 at the smaller bearing (the order a scan
  // meets them in; along +(-sin alpha, cos alpha)).
  Eigen::Vector2d p0 = Eigen::Vector2d::Zero(), p1 = Eigen::Vector2d::Zero();
  // False when there is no line: fewer than 2 points, all (nearly) at one place, no preferred
  // direction (isotropic scatter), or non-finite input. An invalid fit has alpha = r = chi2 = 0 and
  // cov = kInvalidLineVariance * I.
  bool valid = false;

  // chi2 / (points - 2); 0 for two points (an exact fit).
  double chi2_per_dof() const { return points > 2 ? chi2 / (points - 2) : 0.0; }
  double length() const { return (p1 - p0).norm(); }
};

// The variance an invalid fit reports on its diagonal: finite (nothing downstream turns it into a
// NaN) and large enough that no gate passes it.
inline constexpr double kInvalidLineVariance = 1e12;

// Weighted total least squares: minimises sum w_i (n . p_i - r)^2, n = (cos alpha, sin alpha),
// with w_i = 1 / (n^T C_i n), each point's covariance projected on the line normal. The weights
// start isotropic (2 / trace C_i) and are recomputed twice with the fitted normal. cov is the
// first-order propagation of every point's full covariance C_i through the fit (the
// implicit-function Jacobian of the normal equations).
LineFit fit_line(std::span<const ScanPoint2> points);

// The squared Mahalanobis distance between two lines' (alpha, r) under the sum of their
// covariances, with the angle difference wrapped and, for lines near the origin, the r >= 0
// sign flip allowed for: (alpha, r) and (alpha + pi, -r) are the same line, the smaller distance
// of the two representations is returned. Infinity when the summed covariance is singular.
double line_mahalanobis2(double alpha_a, double r_a, const Eigen::Matrix2d& cov_a, double alpha_b,
                         double r_b, const Eigen::Matrix2d& cov_b);

struct LineExtractionConfig {
  int window = 7;  // n_w, points per sliding window (at least 3)
  // A window is line-like when its fit's chi2 / (n_w - 2) is at most this. 5.0 for n_w = 7: chi2(5)
  // exceeds 25 with probability 1.4e-4, so a straight wall's windows hardly ever fail by chance
  // (each failure cuts the wall, for the fusion to join again); corners are cut by the windows
  // over them or else by the groups' refits (segment_chi2_per_dof).
  double window_chi2_per_dof = 5.0;
  // A refitted group, and every fused segment, must have chi2 / (points - 2) at most this: a
  // group above it is split where two lines fit it best (a corner or bend the windows did not
  // see), a fusion above it is refused.
  double segment_chi2_per_dof = 3.0;
  // Gate on the squared Mahalanobis distance between consecutive windows' lines (under the sum
  // of their covariances): above it the group ends. Windows share n_w - 1 points, so this only
  // cuts at abrupt changes.
  double window_gate_chi2 = 9.21;
  // Gate for fusing collinear segments (2 dof, alpha = 0.01).
  double fusion_chi2 = 9.21;
  // Two segments are fused only when the gap between their extents along the line is at most
  // this (a doorway keeps a wall in two segments); < 0: any gap.
  double fusion_max_gap_m = 0.5;
  // No window, hence no group, bridges two consecutive points farther apart than this.
  double max_gap_m = 0.5;
  // A point at a group's end whose residual exceeds this many sigmas (against the residual's own
  // variance: the point's covariance projected on the normal, less the fit's variance there) is
  // trimmed off; a free neighbour of a final segment within it (against the sum) joins it.
  double max_point_residual_sigma = 3.0;
  int min_points = 8;         // segments with fewer supporting points are dropped
  double min_length_m = 0.4;  // segments shorter than this (endpoint to endpoint) are dropped
  // A 360 deg scan: the last and first points are neighbours, a wall crossing the seam at
  // bearing +-pi is one segment. false for a fan (a 180 deg CARMEN scan).
  bool circular = true;
};

// The line segments of a scan whose points are sorted by bearing (each point with its own
// covariance), in the scan's frame, ordered by the bearing of p0. Non-finite points are ignored.
// Empty for fewer than `window` usable points. No NaN comes out of any input.
std::vector<LineSegment> extract_lines(std::span<const ScanPoint2> points,
                                       const LineExtractionConfig& config = {});

}  // namespace yawscan::core::map2d
