// Line extraction (see header and docs/map2d.md "Line extraction").
#include "yawscan/core/map2d/line_extraction.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <utility>

namespace yawscan::core::map2d {

namespace {

using Eigen::Matrix2d;
using Eigen::Vector2d;

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMinVariance = 1e-12;  // m^2: floor of a point's variance along the normal
constexpr double kMinSpread = 1e-6;     // m: points closer together than this make no line
constexpr int kReweightings = 2;        // fit_line's weight iterations after the isotropic one
constexpr int kMaxTrimRounds = 8;       // refits while trimming a group's ends
constexpr std::size_t kMinSupport = 3;  // fewer points make no candidate segment

// Weighted first and second moments of points (about some origin).
struct Moments {
  double w = 0.0, x = 0.0, y = 0.0, xx = 0.0, xy = 0.0, yy = 0.0;

  void add(double wi, double xi, double yi) {
    const double wx = wi * xi, wy = wi * yi;
    w += wi;
    x += wx;
    y += wy;
    xx += wx * xi;
    xy += wx * yi;
    yy += wy * yi;
  }
  Moments operator-(const Moments& o) const {
    return {w - o.w, x - o.x, y - o.y, xx - o.xx, xy - o.xy, yy - o.yy};
  }
};

// A line x c + y s = r with (c, s) = (cos alpha, sin alpha), r >= 0.
struct Line {
  double r = 0.0, c = 1.0, s = 0.0;
  double alpha() const {  // in (-pi, pi] (atan2(-0, c < 0) is -pi)
    const double a = std::atan2(s, c);
    return a <= -kPi ? a + 2.0 * kPi : a;
  }
};

// wrap_angle without std::remainder (slow, and this runs per window): a few turns at most.
double wrap_pi(double a) {
  if (!(std::abs(a) < 8.0 * kPi)) return wrap_angle(a);
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

// The line minimising sum w (n . p - r)^2 for moments taken about (ox, oy). False when the
// points' spread along the line is below kMinSpread (one place: no direction).
bool solve_line(const Moments& m, double ox, double oy, Line& out) {
  if (!(m.w > 0.0)) return false;
  const double mx = m.x / m.w, my = m.y / m.w;
  const double sxx = m.xx - m.x * mx, sxy = m.xy - m.x * my, syy = m.yy - m.y * my;
  // sum w (n . (p - mean))^2 = (Sxx + Syy)/2 + (Sxx - Syy)/2 cos 2a + Sxy sin 2a is least at
  // 2a = atan2(Y, X) with (X, Y) = (Syy - Sxx, -2 Sxy); h = |(X, Y)| is the eigenvalues' gap.
  const double big_x = syy - sxx, big_y = -2.0 * sxy;
  const double h = std::sqrt(big_x * big_x + big_y * big_y);
  // The scatter matrix's larger eigenvalue: W times the variance along the line.
  const double along = 0.5 * (sxx + syy + h);
  if (!(along > kMinSpread * kMinSpread * m.w)) return false;
  // cos a and sin a from 2a by the half-angle formulas (a in (-pi/2, pi/2], cos a >= 0), each
  // branch free of cancellation.
  double c, s;
  if (big_x >= 0.0) {
    c = std::sqrt((h + big_x) / (2.0 * h));
    s = big_y / (2.0 * h * c);
  } else {
    s = std::copysign(std::sqrt((h - big_x) / (2.0 * h)), big_y);
    c = big_y / (2.0 * h * s);
    if (s < 0.0 && c == 0.0) s = 1.0;  // exactly a = pi/2, as atan2(+0, X < 0) gives
  }
  double r = c * (ox + mx) + s * (oy + my);
  if (r < 0.0) {
    r = -r;
    c = -c;
    s = -s;
  }
  if (!std::isfinite(r) || !std::isfinite(c) || !std::isfinite(s)) return false;
  out = {r, c, s};
  return true;
}

// n^T C n for the normal n = (c, s) and C = [cxx cxy; cxy cyy].
double normal_variance(double c, double s, double cxx, double cxy, double cyy) {
  return std::max(c * c * cxx + 2.0 * c * s * cxy + s * s * cyy, kMinVariance);
}

// The fit's Hessian H and the propagated M = sum G_i C_i G_i^T of E = sum w_i (n . p_i - r)^2
// (both halved), accumulated point by point, and the chi2 of the points.
//   d = n . p - r, u = n' . p with n' = dn/dalpha = (-s, c), dn'/dalpha = -n;
//   H = [sum w (u^2 - d (d + r)), -sum w u; ., sum w];
//   G_i = d(grad E)/dp_i = w [u n + d n'; -n] (rows alpha, r);
//   cov(alpha, r) = H^-1 M H^-1 (the implicit-function Jacobian -H^-1 G_i, per point).
struct CovAccum {
  double haa = 0.0, har = 0.0, hrr = 0.0, maa = 0.0, mar = 0.0, mrr = 0.0, chi2 = 0.0;

  // Adds point (px, py) with covariance (cxx, cxy, cyy) and fit weight w; returns its residual.
  double add(double px, double py, double cxx, double cxy, double cyy, double w, const Line& l) {
    const double c = l.c, s = l.s;
    const double d = c * px + s * py - l.r;
    const double u = c * py - s * px;
    const double ncn = normal_variance(c, s, cxx, cxy, cyy);
    const double ncm = c * s * (cyy - cxx) + (c * c - s * s) * cxy;    // n^T C n'
    const double mcm = s * s * cxx - 2.0 * c * s * cxy + c * c * cyy;  // n'^T C n'
    haa += w * (u * u - d * (d + l.r));
    har -= w * u;
    hrr += w;
    const double w2 = w * w;
    maa += w2 * (u * u * ncn + 2.0 * u * d * ncm + d * d * mcm);
    mar -= w2 * (u * ncn + d * ncm);
    mrr += w2 * ncn;
    chi2 += d * d / ncn;
    return d;
  }

  // H^-1 M H^-1; false when H is singular or the result not finite.
  bool covariance(Matrix2d& out) const {
    const double det = haa * hrr - har * har;
    if (!(det > 1e-14 * std::abs(haa * hrr))) return false;
    Matrix2d hinv;
    hinv << hrr / det, -har / det, -har / det, haa / det;
    Matrix2d m;
    m << maa, mar, mar, mrr;
    out = hinv * m * hinv;
    out(0, 1) = out(1, 0) = 0.5 * (out(0, 1) + out(1, 0));
    return out.allFinite() && out(0, 0) > 0.0 && out(1, 1) > 0.0;
  }
};

LineFit invalid_fit(std::size_t points) {
  LineFit f;
  f.points = static_cast<int>(points);
  f.cov = Matrix2d::Identity() * kInvalidLineVariance;
  return f;
}

// fit_line over points at(0) .. at(m - 1) (at returns const ScanPoint2&).
template <class At>
LineFit fit_points(std::size_t m, const At& at) {
  if (m < 2) return invalid_fit(m);
  const Vector2d o = at(0).p;
  if (!o.allFinite()) return invalid_fit(m);
  Line line;
  for (int it = 0; it <= kReweightings; ++it) {
    Moments mo;
    for (std::size_t i = 0; i < m; ++i) {
      const ScanPoint2& q = at(i);
      const Matrix2d& cv = q.cov;
      const double w = it == 0
                           ? 2.0 / std::max(cv(0, 0) + cv(1, 1), 2.0 * kMinVariance)
                           : 1.0 / normal_variance(line.c, line.s, cv(0, 0), cv(0, 1), cv(1, 1));
      mo.add(w, q.p.x() - o.x(), q.p.y() - o.y());
    }
    if (!solve_line(mo, o.x(), o.y(), line)) return invalid_fit(m);
  }
  CovAccum acc;
  double t0 = kInf, t1 = -kInf;
  for (std::size_t i = 0; i < m; ++i) {
    const ScanPoint2& q = at(i);
    const Matrix2d& cv = q.cov;
    const double w = 1.0 / normal_variance(line.c, line.s, cv(0, 0), cv(0, 1), cv(1, 1));
    acc.add(q.p.x(), q.p.y(), cv(0, 0), cv(0, 1), cv(1, 1), w, line);
    const double t = line.c * q.p.y() - line.s * q.p.x();
    t0 = std::min(t0, t);
    t1 = std::max(t1, t);
  }
  LineFit f = invalid_fit(m);
  Matrix2d cov;
  if (!acc.covariance(cov) || !std::isfinite(acc.chi2)) return f;
  f.alpha = line.alpha();
  f.r = line.r;
  f.cov = cov;
  f.chi2 = acc.chi2;
  const Vector2d n(line.c, line.s), along(-line.s, line.c);
  f.p0 = line.r * n + t0 * along;
  f.p1 = line.r * n + t1 * along;
  f.valid = true;
  return f;
}

// A supporting point's residual to its fit, standardised: d / sqrt(sigma^2 - var_line), sigma^2
// its covariance projected on the normal and var_line the fit's variance along the normal at the
// point ((u, -1) cov (u, -1)^T, u = n' . p). The residual of a point in the fit has that
// variance (1 - its leverage, times sigma^2), so a short segment's end points, which pull the
// line towards them, are not excused by it.
double residual_sigmas(const LineFit& f, double c, double s, const ScanPoint2& q) {
  const double d = c * q.p.x() + s * q.p.y() - f.r;
  const double u = c * q.p.y() - s * q.p.x();
  const double var = normal_variance(c, s, q.cov(0, 0), q.cov(0, 1), q.cov(1, 1));
  const double var_line = u * u * f.cov(0, 0) - 2.0 * u * f.cov(0, 1) + f.cov(1, 1);
  return std::abs(d) / std::sqrt(std::max(var - var_line, 0.05 * var));
}

// One sliding window's line.
struct WindowFit {
  double alpha = 0.0, r = 0.0, chi2 = 0.0;
  Matrix2d cov = Matrix2d::Zero();
  bool line_like = false;
};

// A candidate segment: its fit, its supporting points (indices into the usable points) and the
// points it gave up to a neighbour that fits them better (at a corner): they no longer pull its
// line, but its extent still reaches them.
struct Candidate {
  LineFit fit;
  std::vector<std::uint32_t> support;
  std::vector<std::uint32_t> ceded;
};

// Along-line extent gap between two fits, measured on a's direction (<= 0: they overlap).
double extent_gap(const LineFit& a, const LineFit& b) {
  const Vector2d along(-std::sin(a.alpha), std::cos(a.alpha));
  const double a0 = along.dot(a.p0), a1 = along.dot(a.p1);
  const double b0 = along.dot(b.p0), b1 = along.dot(b.p1);
  return std::max(std::min(a0, a1), std::min(b0, b1)) -
         std::min(std::max(a0, a1), std::max(b0, b1));
}

class Extractor {
 public:
  Extractor(std::span<const ScanPoint2> points, const LineExtractionConfig& config)
      : points_(points), config_(config) {}

  std::vector<LineSegment> run();

 private:
  const ScanPoint2& usable(std::size_t i) const { return points_[usable_[i]]; }
  void fit_windows();
  void group_windows();
  void refine_group(std::size_t first, std::size_t count);
  double scatter(std::size_t i, std::size_t j) const;
  bool fit_spread(std::size_t i, std::size_t j) const;
  std::size_t best_split(std::size_t a, std::size_t b) const;
  void resolve_shared();
  void extend();
  void widen();
  bool keep(const LineFit& f) const {
    return f.valid && f.points >= config_.min_points && f.length() >= config_.min_length_m;
  }
  void fuse();
  double pair_distance(const Candidate& a, const Candidate& b) const;

  std::span<const ScanPoint2> points_;
  LineExtractionConfig config_;
  std::vector<std::uint32_t> usable_;  // indices of the finite points
  std::size_t n_ = 0;                  // usable points
  std::size_t nw_ = 0;                 // window
  std::size_t windows_ = 0;            // windows (n for a circular scan)
  bool circular_ = false;
  // The usable points in scan order, extended by nw - 1 wrapped ones when circular.
  std::vector<double> x_, y_, cxx_, cxy_, cyy_, wiso_;
  std::vector<Moments> prefix_;      // prefix_[q] = moments of points [0, q)
  std::vector<std::uint32_t> gaps_;  // gaps_[q] = gaps among the pairs (i, i + 1), i < q
  std::vector<WindowFit> win_;
  std::vector<std::uint32_t> scratch_;  // the group being refined: its points' usable indices
  std::vector<Moments> split_prefix_;   // and their prefix moments
  std::vector<Candidate> candidates_;
};

std::vector<LineSegment> Extractor::run() {
  nw_ = static_cast<std::size_t>(std::max(config_.window, 3));
  usable_.reserve(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const ScanPoint2& q = points_[i];
    if (q.p.allFinite() && q.cov.allFinite()) usable_.push_back(static_cast<std::uint32_t>(i));
  }
  n_ = usable_.size();
  if (n_ < nw_) return {};
  circular_ = config_.circular && n_ > nw_;
  windows_ = circular_ ? n_ : n_ - nw_ + 1;
  fit_windows();
  group_windows();
  resolve_shared();
  fuse();
  extend();
  widen();

  std::vector<LineSegment> out;
  for (const Candidate& c : candidates_) {
    const LineFit& f = c.fit;
    if (!keep(f)) continue;
    LineSegment s;
    s.alpha = f.alpha;
    s.r = f.r;
    s.cov = f.cov;
    s.p0 = f.p0;
    s.p1 = f.p1;
    s.points = f.points;
    for (const std::uint32_t p : c.support) s.object_points += usable(p).object ? 1 : 0;
    out.push_back(s);
  }
  std::sort(out.begin(), out.end(), [](const LineSegment& a, const LineSegment& b) {
    return std::atan2(a.p0.y(), a.p0.x()) < std::atan2(b.p0.y(), b.p0.x());
  });
  return out;
}

void Extractor::fit_windows() {
  const std::size_t ext = circular_ ? n_ + nw_ - 1 : n_;
  for (auto* v : {&x_, &y_, &cxx_, &cxy_, &cyy_, &wiso_}) v->resize(ext);
  prefix_.assign(ext + 1, Moments{});
  gaps_.assign(ext, 0);
  const double max_gap2 = config_.max_gap_m * config_.max_gap_m;
  for (std::size_t q = 0; q < ext; ++q) {
    const ScanPoint2& p = usable(q % n_);
    x_[q] = p.p.x();
    y_[q] = p.p.y();
    cxx_[q] = p.cov(0, 0);
    cxy_[q] = 0.5 * (p.cov(0, 1) + p.cov(1, 0));
    cyy_[q] = p.cov(1, 1);
    wiso_[q] = 2.0 / std::max(cxx_[q] + cyy_[q], 2.0 * kMinVariance);
    prefix_[q + 1] = prefix_[q];
    prefix_[q + 1].add(wiso_[q], x_[q], y_[q]);
    if (q > 0) {
      const double dx = x_[q] - x_[q - 1], dy = y_[q] - y_[q - 1];
      gaps_[q] = gaps_[q - 1] + (dx * dx + dy * dy > max_gap2 ? 1u : 0u);
    }
  }
  // Window k holds points k .. k + nw - 1: its isotropic-weight line from the prefix sums, then
  // one pass over its points for the chi2 (normal-projected variances) and the covariance.
  win_.assign(windows_, WindowFit{});
  const double max_chi2 = config_.window_chi2_per_dof * static_cast<double>(nw_ - 2);
  for (std::size_t k = 0; k < windows_; ++k) {
    const std::size_t last = k + nw_ - 1;
    if (gaps_[last] != gaps_[k]) continue;  // a gap between two of its points
    const double cx = x_[last] - x_[k], cy = y_[last] - y_[k];
    if (cx * cx + cy * cy < kMinSpread * kMinSpread) continue;
    Line line;
    if (!solve_line(prefix_[last + 1] - prefix_[k], 0.0, 0.0, line)) continue;
    CovAccum acc;
    for (std::size_t q = k; q <= last; ++q) {
      acc.add(x_[q], y_[q], cxx_[q], cxy_[q], cyy_[q], wiso_[q], line);
    }
    if (!(acc.chi2 <= max_chi2)) continue;
    WindowFit& w = win_[k];
    if (!acc.covariance(w.cov)) continue;
    w.alpha = line.alpha();
    w.r = line.r;
    w.chi2 = acc.chi2;
    w.line_like = true;
  }
}

void Extractor::group_windows() {
  // Walk the windows from one that follows a non-line-like window, so that on a circular scan
  // no group is cut by the place the walk starts. When all are line-like (a room whose corners
  // are too obtuse for the windows to see) start at the middle of the window least like a line,
  // the likeliest corner.
  std::size_t start = 0;
  if (circular_) {
    std::size_t worst = 0;
    bool found = false;
    for (std::size_t k = 0; k < windows_ && !found; ++k) {
      if (!win_[(k + windows_ - 1) % windows_].line_like) {
        start = k;
        found = true;
      }
      if (win_[k].chi2 > win_[worst].chi2) worst = k;
    }
    if (!found) start = (worst + nw_ / 2) % windows_;
  }
  const auto window_at = [&](std::size_t t) -> const WindowFit& {
    return win_[(start + t) % windows_];
  };
  const auto close = [&](std::size_t a, std::size_t b) {  // windows a .. b of the walk
    refine_group((start + a) % n_, std::min(b - a + nw_, n_));
  };
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::size_t group = kNone;  // walk position of the current group's first window
  for (std::size_t t = 0; t < windows_; ++t) {
    const WindowFit& w = window_at(t);
    if (!w.line_like) {
      if (group != kNone) close(group, t - 1);
      group = kNone;
      continue;
    }
    if (group == kNone) {
      group = t;
      continue;
    }
    // Consecutive windows agree, as far as their fits tell (their summed covariance).
    const WindowFit& prev = window_at(t - 1);
    if (line_mahalanobis2(prev.alpha, prev.r, prev.cov, w.alpha, w.r, w.cov) >
        config_.window_gate_chi2) {
      close(group, t - 1);
      group = t;
    }
  }
  if (group != kNone) close(group, windows_ - 1);
}

// The sum of w d^2 of the best line through the group's points [i, j) (isotropic weights): the
// smaller eigenvalue of their scatter matrix.
double Extractor::scatter(std::size_t i, std::size_t j) const {
  const Moments m = split_prefix_[j] - split_prefix_[i];
  if (!(m.w > 0.0)) return 0.0;
  const double mx = m.x / m.w, my = m.y / m.w;
  const double sxx = m.xx - m.x * mx, sxy = m.xy - m.x * my, syy = m.yy - m.y * my;
  const double half_gap = 0.5 * (sxx - syy);
  return std::max(0.0, 0.5 * (sxx + syy) - std::sqrt(half_gap * half_gap + sxy * sxy));
}

// Whether the group's points [i, j) are spread over more than kMinSpread (not all at one place).
bool Extractor::fit_spread(std::size_t i, std::size_t j) const {
  const Moments m = split_prefix_[j] - split_prefix_[i];
  if (!(m.w > 0.0)) return false;
  const double mx = m.x / m.w, my = m.y / m.w;
  const double trace = (m.xx - m.x * mx) + (m.yy - m.y * my);
  return trace > kMinSpread * kMinSpread * m.w;
}

// The k in (a + 1, b - 1) for which lines through [a, k) and [k, b) leave the least scatter.
std::size_t Extractor::best_split(std::size_t a, std::size_t b) const {
  std::size_t at = a + (b - a) / 2;
  double best = kInf;
  for (std::size_t k = a + 2; k + 2 <= b; ++k) {
    const double cost = scatter(a, k) + scatter(k, b);
    if (cost < best) {
      best = cost;
      at = k;
    }
  }
  return at;
}

// Refits a group of `count` consecutive points from `first` (wrapping on a circular scan), splits
// it where it is not line-like as a whole (into the two lines that fit best, recursively), and
// trims the ends of the parts of points off their lines. Adds the candidates it leaves.
void Extractor::refine_group(std::size_t first, std::size_t count) {
  scratch_.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    scratch_[i] = static_cast<std::uint32_t>((first + i) % n_);
  }
  const auto point = [&](std::size_t i) -> const ScanPoint2& { return usable(scratch_[i]); };
  // Prefix moments of the group's points (isotropic weights, about its first point) for
  // best_split.
  split_prefix_.assign(count + 1, Moments{});
  const std::size_t u0 = scratch_[0];
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t u = scratch_[i];
    split_prefix_[i + 1] = split_prefix_[i];
    split_prefix_[i + 1].add(wiso_[u], x_[u] - x_[u0], y_[u] - y_[u0]);
  }
  std::vector<std::pair<std::size_t, std::size_t>> todo{{0, count}};  // ranges [a, b)
  while (!todo.empty()) {
    std::size_t a = todo.back().first, b = todo.back().second;  // (no binding: clang 14 lambdas)
    todo.pop_back();
    if (b - a < kMinSupport) continue;
    LineFit fit =
        fit_points(b - a, [&](std::size_t i) -> const ScanPoint2& { return point(a + i); });
    if (!fit.valid && !(b - a >= 2 * kMinSupport && fit_spread(a, b))) continue;
    if (!fit.valid || fit.chi2_per_dof() > config_.segment_chi2_per_dof) {
      // Not one line (a corner or bend the windows did not see; far from a line, the fit may
      // not even have a covariance): split where two lines fit best, before any trimming of a
      // compromise fit's ends.
      if (b - a < 2 * kMinSupport) continue;
      const std::size_t at = best_split(a, b);
      todo.emplace_back(a, at);
      todo.emplace_back(at, b);
      continue;
    }
    // Trim the ends of points off the line, refitting what is left.
    for (int round = 0; round < kMaxTrimRounds; ++round) {
      const std::size_t a0 = a, b0 = b;
      const double c = std::cos(fit.alpha), s = std::sin(fit.alpha);
      const auto off = [&](std::size_t i) {
        return residual_sigmas(fit, c, s, point(i)) > config_.max_point_residual_sigma;
      };
      while (b - a > 2 && off(a)) ++a;
      while (b - a > 2 && off(b - 1)) --b;
      if (a == a0 && b == b0) break;
      if (b - a < kMinSupport) break;
      fit = fit_points(b - a, [&](std::size_t i) -> const ScanPoint2& { return point(a + i); });
      if (!fit.valid) break;
    }
    if (!fit.valid || b - a < kMinSupport) continue;
    Candidate c;
    c.fit = fit;
    c.support.assign(scratch_.begin() + static_cast<std::ptrdiff_t>(a),
                     scratch_.begin() + static_cast<std::ptrdiff_t>(b));
    candidates_.push_back(std::move(c));
  }
}

// A point claimed by two candidates (where groups overlap: at corners, the points just past the
// corner may still fit the other wall within their noise) stays with the one it fits best, in
// sigmas; the others are refitted without it and keep it as ceded (for their extent).
void Extractor::resolve_shared() {
  std::vector<std::uint32_t> owner(n_, std::numeric_limits<std::uint32_t>::max());
  std::vector<double> best(n_, kInf);
  bool shared = false;
  for (std::size_t c = 0; c < candidates_.size(); ++c) {
    const LineFit& fit = candidates_[c].fit;
    const double cs = std::cos(fit.alpha), sn = std::sin(fit.alpha);
    for (const std::uint32_t p : candidates_[c].support) {
      shared = shared || best[p] < kInf;
      const double r = residual_sigmas(fit, cs, sn, usable(p));
      if (r < best[p]) {
        best[p] = r;
        owner[p] = static_cast<std::uint32_t>(c);
      }
    }
  }
  if (!shared) return;
  std::size_t kept = 0;
  for (std::size_t c = 0; c < candidates_.size(); ++c) {
    Candidate& cand = candidates_[c];
    const auto lost = std::stable_partition(cand.support.begin(), cand.support.end(),
                                            [&](std::uint32_t p) { return owner[p] == c; });
    if (lost != cand.support.end()) {
      cand.ceded.insert(cand.ceded.end(), lost, cand.support.end());
      cand.support.erase(lost, cand.support.end());
      const auto& sup = cand.support;
      cand.fit = fit_points(sup.size(),
                            [&](std::size_t i) -> const ScanPoint2& { return usable(sup[i]); });
      if (!cand.fit.valid || sup.size() < kMinSupport) continue;
    }
    if (kept != c) candidates_[kept] = std::move(cand);
    ++kept;
  }
  candidates_.resize(kept);
}

double Extractor::pair_distance(const Candidate& a, const Candidate& b) const {
  const double d2 =
      line_mahalanobis2(a.fit.alpha, a.fit.r, a.fit.cov, b.fit.alpha, b.fit.r, b.fit.cov);
  if (!(d2 <= config_.fusion_chi2)) return kInf;
  if (config_.fusion_max_gap_m >= 0.0 && extent_gap(a.fit, b.fit) > config_.fusion_max_gap_m) {
    return kInf;
  }
  return d2;
}

// Agglomerative clustering on the Mahalanobis distance matrix: fuse the closest pair under the
// gate (refit from the union of their points; refused when the union is not line-like), update
// the fused segment's row, until no pair passes.
void Extractor::fuse() {
  const std::size_t m = candidates_.size();
  if (m < 2) return;
  std::vector<double> dist(m * m, kInf);  // upper triangle: dist[i * m + j], i < j
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t j = i + 1; j < m; ++j) {
      dist[i * m + j] = pair_distance(candidates_[i], candidates_[j]);
    }
  }
  std::vector<char> alive(m, 1);
  std::vector<std::uint32_t> stamp(n_, 0);
  std::uint32_t generation = 0;
  std::vector<std::uint32_t> merged;
  for (;;) {
    std::size_t bi = 0, bj = 0;
    double best = kInf;
    for (std::size_t i = 0; i < m; ++i) {
      if (!alive[i]) continue;
      for (std::size_t j = i + 1; j < m; ++j) {
        if (alive[j] && dist[i * m + j] < best) {
          best = dist[i * m + j];
          bi = i;
          bj = j;
        }
      }
    }
    if (best == kInf) break;
    // The union of the two supports (groups next to each other may share points).
    ++generation;
    merged.clear();
    for (const std::size_t s : {bi, bj}) {
      for (const std::uint32_t p : candidates_[s].support) {
        if (stamp[p] != generation) {
          stamp[p] = generation;
          merged.push_back(p);
        }
      }
    }
    const LineFit fit = fit_points(
        merged.size(), [&](std::size_t i) -> const ScanPoint2& { return usable(merged[i]); });
    if (!fit.valid || fit.chi2_per_dof() > config_.segment_chi2_per_dof) {
      dist[bi * m + bj] = kInf;
      continue;
    }
    candidates_[bi].fit = fit;
    candidates_[bi].support.assign(merged.begin(), merged.end());
    auto& ceded = candidates_[bi].ceded;
    ceded.insert(ceded.end(), candidates_[bj].ceded.begin(), candidates_[bj].ceded.end());
    alive[bj] = 0;
    for (std::size_t k = 0; k < m; ++k) {
      if (k == bi || !alive[k]) continue;
      const std::size_t lo = std::min(k, bi), hi = std::max(k, bi);
      dist[lo * m + hi] = pair_distance(candidates_[lo], candidates_[hi]);
    }
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < m; ++i) {
    if (!alive[i]) continue;
    if (kept != i) candidates_[kept] = std::move(candidates_[i]);  // no self-move: it empties
    ++kept;
  }
  candidates_.resize(kept);
}

// Drops the segments too small to output, then grows each other one at both ends, in scan order,
// by the neighbouring points no segment holds that lie on its line: the points a trim or a split
// left behind near corners. It stops at the first point held by another segment, across a gap, or
// off the line (its residual, against the residual's variance sigma^2 + var_line of a point
// outside the fit, above max_point_residual_sigma). Grown segments are refitted.
void Extractor::extend() {
  // What will not be output frees its points first.
  std::erase_if(candidates_, [&](const Candidate& c) { return !keep(c.fit); });
  constexpr std::uint32_t kFree = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> owner(n_, kFree);
  for (std::size_t c = 0; c < candidates_.size(); ++c) {
    for (const std::uint32_t p : candidates_[c].support) owner[p] = static_cast<std::uint32_t>(c);
  }
  const double max_gap2 = config_.max_gap_m * config_.max_gap_m;
  for (std::size_t c = 0; c < candidates_.size(); ++c) {
    Candidate& cand = candidates_[c];
    const LineFit fit = cand.fit;
    const double cs = std::cos(fit.alpha), sn = std::sin(fit.alpha);
    const auto fits = [&](const ScanPoint2& q) {
      const double d = cs * q.p.x() + sn * q.p.y() - fit.r;
      const double u = cs * q.p.y() - sn * q.p.x();
      const double var = normal_variance(cs, sn, q.cov(0, 0), q.cov(0, 1), q.cov(1, 1));
      const double var_line = u * u * fit.cov(0, 0) - 2.0 * u * fit.cov(0, 1) + fit.cov(1, 1);
      return d * d <= config_.max_point_residual_sigma * config_.max_point_residual_sigma *
                          (var + std::max(var_line, 0.0));
    };
    // The support's extreme points along the line (t increases with the bearing).
    std::uint32_t lo = cand.support.front(), hi = lo;
    double tlo = kInf, thi = -kInf;
    for (const std::uint32_t p : cand.support) {
      const double t = cs * y_[p] - sn * x_[p];
      if (t < tlo) {
        tlo = t;
        lo = p;
      }
      if (t > thi) {
        thi = t;
        hi = p;
      }
    }
    const std::size_t before = cand.support.size();
    for (const bool forward : {true, false}) {
      std::size_t at = forward ? hi : lo;
      for (std::size_t steps = 0; steps < n_; ++steps) {
        std::size_t next;
        if (forward) {
          if (at + 1 == n_ && !circular_) break;
          next = (at + 1) % n_;
        } else {
          if (at == 0 && !circular_) break;
          next = (at + n_ - 1) % n_;
        }
        const double dx = x_[next] - x_[at], dy = y_[next] - y_[at];
        if (dx * dx + dy * dy > max_gap2) break;
        if (owner[next] == c) {  // its own (the scan order and the line order may differ)
          at = next;
          continue;
        }
        if (owner[next] != kFree || !fits(usable(next))) break;
        owner[next] = static_cast<std::uint32_t>(c);
        cand.support.push_back(static_cast<std::uint32_t>(next));
        at = next;
      }
    }
    if (cand.support.size() != before) {
      const auto& sup = cand.support;
      const LineFit grown = fit_points(
          sup.size(), [&](std::size_t i) -> const ScanPoint2& { return usable(sup[i]); });
      if (grown.valid) {
        cand.fit = grown;
      } else {  // the support stays what the fit is of
        for (std::size_t i = before; i < sup.size(); ++i) owner[sup[i]] = kFree;
        cand.support.resize(before);
      }
    }
  }
}

// Widens each segment's endpoints to the points it ceded (projected onto its line).
void Extractor::widen() {
  for (Candidate& cand : candidates_) {
    LineFit& f = cand.fit;
    if (cand.ceded.empty() || !f.valid) continue;
    const Vector2d n(std::cos(f.alpha), std::sin(f.alpha)), along(-n.y(), n.x());
    double t0 = along.dot(f.p0), t1 = along.dot(f.p1);
    for (const std::uint32_t p : cand.ceded) {
      const double t = along.x() * x_[p] + along.y() * y_[p];
      t0 = std::min(t0, t);
      t1 = std::max(t1, t);
    }
    f.p0 = f.r * n + t0 * along;
    f.p1 = f.r * n + t1 * along;
  }
}

}  // namespace

LineFit fit_line(std::span<const ScanPoint2> points) {
  return fit_points(points.size(), [&](std::size_t i) -> const ScanPoint2& { return points[i]; });
}

double line_mahalanobis2(double alpha_a, double r_a, const Eigen::Matrix2d& cov_a, double alpha_b,
                         double r_b, const Eigen::Matrix2d& cov_b) {
  const auto d2 = [](double da, double dr, double saa, double sar, double srr) -> double {
    const double det = saa * srr - sar * sar;
    if (!(det > 0.0)) return kInf;
    const double v = (srr * da * da - 2.0 * sar * da * dr + saa * dr * dr) / det;
    if (!(v >= 0.0)) return kInf;  // (round-off on a nearly singular sum, or NaN input)
    return v;
  };
  const double saa = cov_a(0, 0) + cov_b(0, 0), srr = cov_a(1, 1) + cov_b(1, 1);
  const double sar_a = 0.5 * (cov_a(0, 1) + cov_a(1, 0));
  const double sar_b = 0.5 * (cov_b(0, 1) + cov_b(1, 0));
  // b as (alpha_b + pi, -r_b): its covariance's cross term changes sign.
  const double direct = d2(wrap_pi(alpha_a - alpha_b), r_a - r_b, saa, sar_a + sar_b, srr);
  const double flipped = d2(wrap_pi(alpha_a - alpha_b - kPi), r_a + r_b, saa, sar_a - sar_b, srr);
  return std::min(direct, flipped);
}

std::vector<LineSegment> extract_lines(std::span<const ScanPoint2> points,
                                       const LineExtractionConfig& config) {
  return Extractor(points, config).run();
}

}  // namespace yawscan::core::map2d
