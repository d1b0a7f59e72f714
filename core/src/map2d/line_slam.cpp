// LineSlam: SPmodel line-feature EKF SLAM (see header and docs/map2d.md "EKF SLAM").
#include "yawscan/core/map2d/line_slam.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include <Eigen/Cholesky>

namespace yawscan::core::map2d {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kCovFloor = 1e-12;            // added to an observation's (d_y, d_yaw) variances
constexpr Eigen::Index kInitialFeatures = 64;  // state capacity reserved up front
constexpr double kIekfConverged = 1e-10;       // |Δ iterate| below which the IEKF stops early

bool finite(const Pose2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw);
}

// A planar frame as origin and heading's cosine and sine: what the inner loops compose.
struct Cs {
  double x = 0.0, y = 0.0, c = 1.0, s = 0.0;
};
Cs cs_of(const Pose2& p) { return {p.x, p.y, std::cos(p.yaw), std::sin(p.yaw)}; }

// ⊖a ⊕ b.
Cs between(const Cs& a, const Cs& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  return {a.c * dx + a.s * dy, -a.s * dx + a.c * dy, a.c * b.c + a.s * b.s, a.c * b.s - a.s * b.c};
}

// Ad(a⁻¹): d ↦ ⊖a ⊕ d ⊕ a (as adjoint_inverse()).
Eigen::Matrix3d adj_inv(const Cs& a) {
  Eigen::Matrix3d m;
  m << a.c, a.s, -a.y * a.c + a.x * a.s,  //
      -a.s, a.c, a.y * a.s + a.x * a.c,   //
      0.0, 0.0, 1.0;
  return m;
}

// cos and sin of a filter correction: Taylor series while small (error below 1e-15).
void small_sincos(double a, double& c, double& s) {
  if (std::abs(a) < 1e-2) {
    const double a2 = a * a;
    c = 1.0 - a2 / 2.0 + a2 * a2 / 24.0;
    s = a * (1.0 - a2 / 6.0 + a2 * a2 / 120.0);
  } else {
    c = std::cos(a);
    s = std::sin(a);
  }
}

double add_angle(double yaw, double d) {
  const double y = yaw + d;
  return y > kPi || y <= -kPi ? wrap_angle(y) : y;
}

// The pairing's h and Jacobians from the feature's frame in the robot frame (g) and the observed
// frame (e, robot frame): t = ⊖e ⊕ g, the feature's frame in the observed one, h = (t_y, t_yaw).
// Linearised, the feature's frame in the observed frame is t ⊕ (d_F − Ad(t⁻¹) d_E − Ad(g⁻¹) d_R)
// with d_F = Bᵀ p_F, d_E = Bᵀ p_E; M = ∂B(t ⊕ δ)/∂δ.
LinePairing pairing_from(const Cs& g, const Cs& e) {
  const Cs t = between(e, g);
  Eigen::Matrix<double, 2, 3> m;
  m << t.s, t.c, 0.0, 0.0, 0.0, 1.0;
  LinePairing out;
  out.h = {t.y, std::atan2(t.s, t.c)};
  out.robot = -m * adj_inv(g);
  out.feature = m.rightCols<2>();
  out.observation = -(m * adj_inv(t)).rightCols<2>();
  return out;
}

// S⁻¹ for a 2x2 S; false when S is not positive definite.
bool solve2(const Eigen::Matrix2d& s, Eigen::Matrix2d& inverse) {
  const double det = s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0);
  if (!(det > 0.0) || !(s(0, 0) > 0.0) || !std::isfinite(det)) return false;
  inverse << s(1, 1) / det, -s(0, 1) / det, -s(1, 0) / det, s(0, 0) / det;
  return true;
}

}  // namespace

ObservedLine observed_line(const LineSegment& segment, double heading_sigma_rad) {
  ObservedLine o;
  o.points = segment.points;
  o.object = 2 * segment.object_points > segment.points;
  if (!std::isfinite(segment.alpha) || !std::isfinite(segment.r) || !segment.cov.allFinite() ||
      !segment.p0.allFinite() || !segment.p1.allFinite() || segment.cov(0, 0) < 0.0 ||
      segment.cov(1, 1) < 0.0) {
    return o;
  }
  const Eigen::Vector2d n(std::cos(segment.alpha), std::sin(segment.alpha));
  const Eigen::Vector2d t(-n.y(), n.x());
  const double s_mid = t.dot(0.5 * (segment.p0 + segment.p1));
  const Eigen::Vector2d origin = segment.r * n + s_mid * t;
  o.frame = {origin.x(), origin.y(), wrap_angle(segment.alpha + 0.5 * kPi)};
  const double a = t.dot(segment.p0) - s_mid, b = t.dot(segment.p1) - s_mid;
  o.s0 = std::min(a, b);
  o.s1 = std::max(a, b);
  // A frame at the line's point s_mid (along t from the foot of the normal), y axis −n, perturbed
  // by (d_y, d_yaw): δalpha = d_yaw, δr = s_mid d_yaw − d_y.
  Eigen::Matrix2d j;
  j << s_mid, -1.0, 1.0, 0.0;
  Eigen::Matrix2d sym = 0.5 * (segment.cov + segment.cov.transpose());
  if (heading_sigma_rad > 0.0 && std::isfinite(heading_sigma_rad)) {
    sym(0, 0) += heading_sigma_rad * heading_sigma_rad;
  }
  o.cov = j * sym * j.transpose();
  o.cov.diagonal().array() += kCovFloor;
  o.valid = o.cov.allFinite();
  return o;
}

ObservedLine flipped(const ObservedLine& line) {
  ObservedLine o = line;
  o.frame.yaw = wrap_angle(line.frame.yaw + kPi);
  o.cov(0, 1) = -line.cov(0, 1);
  o.cov(1, 0) = -line.cov(1, 0);
  o.s0 = -line.s1;
  o.s1 = -line.s0;
  return o;
}

LinePairing line_pairing(const Pose2& robot, const Pose2& feature, const Pose2& observed) {
  return pairing_from(between(cs_of(robot), cs_of(feature)), cs_of(observed));
}

Eigen::Matrix<double, 2, 3> new_feature_jacobian(const Pose2& observed) {
  return adjoint_inverse(observed).bottomRows<2>();
}

LineSlam::LineSlam(LineSlamConfig config) : config_(config), pending_(config.odometry) {
  reserve_state(3 + 2 * kInitialFeatures);
  replaced_.reserve(kInitialFeatures);
  p_.setZero();
}

void LineSlam::reserve_state(Eigen::Index dim) {
  if (dim <= p_.rows()) return;
  const Eigen::Index cap = std::max<Eigen::Index>(dim, 2 * p_.rows());
  Eigen::MatrixXd grown = Eigen::MatrixXd::Zero(cap, cap);
  if (p_.rows() > 0) grown.topLeftCorner(dim_, dim_) = p_.topLeftCorner(dim_, dim_);
  p_.swap(grown);
  delta_.setZero(cap);
  w_.setZero(cap, 2);
}

Eigen::Matrix3d LineSlam::p_robot() const {
  Eigen::Matrix3d m = p_.topLeftCorner<3, 3>();
  m.triangularView<Eigen::StrictlyUpper>() = m.transpose();
  return m;
}

Eigen::Matrix<double, 3, 2> LineSlam::p_cross(Eigen::Index i) const {
  return p_.block<2, 3>(i, 0).transpose();
}

Eigen::Matrix2d LineSlam::p_feature(Eigen::Index i) const {
  Eigen::Matrix2d m;
  m << p_(i, i), p_(i + 1, i), p_(i + 1, i), p_(i + 1, i + 1);
  return m;
}

Eigen::MatrixXd LineSlam::covariance() const {
  Eigen::MatrixXd m = p_.topLeftCorner(dim_, dim_);
  m.triangularView<Eigen::StrictlyUpper>() = m.transpose();
  return m;
}

void LineSlam::predict_to(const Pose2& odometry, const Eigen::Vector2d& tilt) {
  if (!finite(odometry)) return;
  const bool tilt_ok = tilt.allFinite();
  if (tilt_ok && !tilt_known_) {  // the first measured tilt is the reference, not a change
    tilt_known_ = true;
    tilt_ref_ = tilt;
  }
  if (!started_) {
    started_ = true;
    odometry_ = odometry;
    robot_ = anchor_.inverse() * odometry;
    return;
  }
  const Pose2 u = odometry_.inverse() * odometry;
  odometry_ = odometry;
  robot_ = robot_ * u;
  const double tilted =
      tilt_ok ? tilt_change(tilt_ref_, tilt, config_.odometry.tilt_deadband_rad) : 0.0;
  pending_.add(u, tilted);
}

Eigen::Matrix3d LineSlam::pose_cov() const {
  // World ⊕ robot: x_true = A ⊕ d_A ⊕ X ⊕ d_X = A ⊕ X ⊕ (Ad(X⁻¹) d_A + d_X), independent parts.
  const Eigen::Matrix3d a = adjoint_inverse(robot_);
  const Eigen::Matrix3d& f = pending_.jacobian();
  return a * anchor_cov_ * a.transpose() + f * p_robot() * f.transpose() + pending_.covariance();
}

void LineSlam::apply_prediction() {
  if (pending_.steps() == 0) return;
  // The process Jacobian F updates the robot's rows and columns (paper 001 §III-B).
  const Eigen::Matrix3d& f = pending_.jacobian();
  p_.topLeftCorner<3, 3>() = f * p_robot() * f.transpose() + pending_.covariance();
  for (Eigen::Index k = 3; k < dim_; ++k) {
    const Eigen::Vector3d v = f * p_.block<1, 3>(k, 0).transpose();
    p_.block<1, 3>(k, 0) = v.transpose();
  }
  pending_.reset();
}

void LineSlam::reanchor() {
  // Only with an empty map: the state is the robot alone, and the map frame moves to it.
  const Eigen::Matrix3d a = adjoint_inverse(robot_);
  anchor_cov_ = a * anchor_cov_ * a.transpose() + p_robot();
  anchor_cov_ = 0.5 * (anchor_cov_ + anchor_cov_.transpose());
  anchor_ = anchor_ * robot_;
  robot_ = Pose2{};
  p_.topLeftCorner<3, 3>().setZero();
}

void LineSlam::predict_features() {
  const Cs x = cs_of(robot_);
  for (std::size_t k = 0; k < frames_.size(); ++k) {
    const Frame& f = frames_[k];
    const Cs g = between(x, {f.pose.x, f.pose.y, f.c, f.s});
    predicted_[k] = {g.x, g.y, g.c, g.s};
  }
}

LineSlam::Candidate LineSlam::associate(std::size_t index, double gate_chi2,
                                        std::span<const int> skip) const {
  Candidate best;
  const ObservedLine& obs = obs_[index];
  const double ce = obs_dir_[index].x(), se = obs_dir_[index].y();
  const Eigen::Vector2d q0(obs.frame.x + obs.s0 * ce, obs.frame.y + obs.s0 * se);
  const Eigen::Vector2d q1(obs.frame.x + obs.s1 * ce, obs.frame.y + obs.s1 * se);
  const Eigen::Matrix3d prr = p_robot();
  for (std::size_t f = 0; f < frames_.size(); ++f) {
    if (std::find(skip.begin(), skip.end(), static_cast<int>(f)) != skip.end()) continue;
    const MapFeature& feature = map_.features[f];
    const Predicted& pr = predicted_[f];
    // Overlap first (cheap): the observation's endpoints projected onto the map line.
    const double u0 = (q0.x() - pr.x) * pr.c + (q0.y() - pr.y) * pr.s;
    const double u1 = (q1.x() - pr.x) * pr.c + (q1.y() - pr.y) * pr.s;
    const double overlap =
        std::min(std::max(u0, u1), feature.s1) - std::max(std::min(u0, u1), feature.s0);
    if (!(overlap > config_.min_overlap_m) || overlap <= best.overlap) continue;
    // The robot on the other side of the line than when the feature was made: the other face.
    if (config_.faces_have_sides && (pr.s * pr.x - pr.c * pr.y) * frames_[f].side < 0.0) continue;
    // The validation gate on the infinite lines, the observation turned to the feature's way.
    const bool flip = pr.c * ce + pr.s * se < 0.0;
    const Cs e{obs.frame.x, obs.frame.y, flip ? -ce : ce, flip ? -se : se};
    const LinePairing pa = pairing_from({pr.x, pr.y, pr.c, pr.s}, e);
    Eigen::Matrix2d r = obs.cov;
    if (flip) r(0, 1) = r(1, 0) = -obs.cov(0, 1);  // as flipped()
    const Eigen::Index i = 3 + 2 * static_cast<Eigen::Index>(f);
    const Eigen::Matrix2d cross = pa.robot * p_cross(i) * pa.feature.transpose();
    const Eigen::Matrix2d s = pa.robot * prr * pa.robot.transpose() + cross + cross.transpose() +
                              pa.feature * p_feature(i) * pa.feature.transpose() +
                              pa.observation * r * pa.observation.transpose();
    Eigen::Matrix2d s_inv;
    if (!solve2(s, s_inv)) continue;
    const double d2 = pa.h.dot(s_inv * pa.h);
    if (!(d2 < gate_chi2)) continue;
    best = {static_cast<int>(f), overlap, d2, s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0), flip};
  }
  return best;
}

void LineSlam::integrate(const ObservedLine& obs_in, const Candidate& c) {
  const ObservedLine obs = c.flip ? flipped(obs_in) : obs_in;
  const Cs e = cs_of(obs.frame);
  const auto f = static_cast<std::size_t>(c.feature);
  const Eigen::Index i = 3 + 2 * static_cast<Eigen::Index>(f);
  // The local 5x5 prior over (robot, feature).
  Eigen::Matrix<double, 5, 5> pl;
  pl.topLeftCorner<3, 3>() = p_robot();
  pl.topRightCorner<3, 2>() = p_cross(i);
  pl.bottomLeftCorner<2, 3>() = p_cross(i).transpose();
  pl.bottomRightCorner<2, 2>() = p_feature(i);
  // Iterated EKF: relinearise at x_0 ⊞ δ_k; δ_{k+1} = K_k (−h(x_k) + H_k δ_k). Only the robot's
  // and the feature's parts of δ_k enter h and H, so the iterations are O(1).
  Eigen::Matrix<double, 5, 1> local = Eigen::Matrix<double, 5, 1>::Zero();
  Eigen::Matrix<double, 2, 5> h = Eigen::Matrix<double, 2, 5>::Zero();
  Eigen::Matrix2d s = Eigen::Matrix2d::Identity();
  Eigen::Vector2d nu = Eigen::Vector2d::Zero();
  bool have = false;
  for (int it = 0; it < std::max(1, config_.iekf_iterations); ++it) {
    const Pose2 x = robot_ * Pose2{local(0), local(1), local(2)};
    const Pose2 fk = frames_[f].pose * Pose2{0.0, local(3), local(4)};
    const LinePairing pa = pairing_from(between(cs_of(x), cs_of(fk)), e);
    Eigen::Matrix<double, 2, 5> hk;
    hk << pa.robot, pa.feature;
    const Eigen::Matrix2d sk =
        hk * pl * hk.transpose() + pa.observation * obs.cov * pa.observation.transpose();
    Eigen::Matrix2d sk_inv;
    if (!solve2(sk, sk_inv)) break;
    h = hk;
    s = sk;
    nu = -pa.h + hk * local;
    have = true;
    const Eigen::Matrix<double, 5, 1> next = pl * hk.transpose() * (sk_inv * nu);
    const bool converged = (next - local).norm() < kIekfConverged;
    local = next;
    if (converged) break;
  }
  if (!have) return;
  const Eigen::LLT<Eigen::Matrix2d> llt(s);
  if (llt.info() != Eigen::Success) return;
  // W = P Hᵀ from the last linearisation, with P's columns of the robot and the feature (only
  // P's lower triangle is kept: rows above a column come from the row of that column).
  const Eigen::Matrix<double, 2, 3> hr = h.leftCols<3>();
  const Eigen::Matrix2d hf = h.rightCols<2>();
  auto w = w_.topRows(dim_);
  w.topRows<3>() = p_robot() * hr.transpose() + p_cross(i) * hf.transpose();
  w.bottomRows(dim_ - 3).noalias() = p_.block(3, 0, dim_ - 3, 3) * hr.transpose();
  if (i > 3)
    w.middleRows(3, i - 3).noalias() += p_.block(i, 3, 2, i - 3).transpose() * hf.transpose();
  w.middleRows<2>(i).noalias() += p_feature(i) * hf.transpose();
  if (dim_ > i + 2) {
    w.bottomRows(dim_ - i - 2).noalias() += p_.block(i + 2, i, dim_ - i - 2, 2) * hf.transpose();
  }
  // δ = W S⁻¹ ν and P ← P − W S⁻¹ Wᵀ as V = W L⁻ᵀ (S = L Lᵀ): δ = V L⁻¹ ν, P ← P − V Vᵀ on
  // the lower triangle, column by column (O(n²), two vector updates per column).
  const Eigen::Matrix2d l_inv = llt.matrixL().solve(Eigen::Matrix2d::Identity());
  // In place (L⁻ᵀ is upper triangular): column 1 first, it still needs the old column 0.
  const Eigen::Matrix2d m = l_inv.transpose();
  w.col(1) = w.col(0) * m(0, 1) + w.col(1) * m(1, 1);
  w.col(0) *= m(0, 0);
  auto delta = delta_.head(dim_);
  delta.noalias() = w * (l_inv * nu);
  for (Eigen::Index j = 0; j < dim_; ++j) {
    const Eigen::Index n = dim_ - j;
    p_.col(j).segment(j, n) -= w(j, 0) * w.col(0).tail(n) + w(j, 1) * w.col(1).tail(n);
  }
  // Apply the errors to the frames and reset them (SPmodel centring).
  robot_ = robot_ * Pose2{delta(0), delta(1), delta(2)};
  for (std::size_t k = 0; k < frames_.size(); ++k) {
    const Eigen::Index j = 3 + 2 * static_cast<Eigen::Index>(k);
    Frame& fr = frames_[k];
    // fr ⊕ (0, d_y, d_yaw)
    fr.pose.x -= fr.s * delta(j);
    fr.pose.y += fr.c * delta(j);
    double cd = 1.0, sd = 0.0;
    small_sincos(delta(j + 1), cd, sd);
    const double rc = fr.c * cd - fr.s * sd, rs = fr.s * cd + fr.c * sd;
    fr.c = rc;
    fr.s = rs;
    fr.pose.yaw = add_angle(fr.pose.yaw, delta(j + 1));
  }
  ++map_.features[f].observations;
  map_.features[f].object_observations += obs.object ? 1 : 0;
  extend(f, obs);
}

void LineSlam::extend(std::size_t k, const ObservedLine& obs) {
  MapFeature& feature = map_.features[k];
  Frame& frame = frames_[k];
  // The observation's endpoints, through the updated robot, into the feature's frame.
  const Cs in_feature = between({frame.pose.x, frame.pose.y, frame.c, frame.s},
                                between(cs_of(robot_.inverse()), cs_of(obs.frame)));
  const double a = in_feature.x + obs.s0 * in_feature.c;
  const double b = in_feature.x + obs.s1 * in_feature.c;
  feature.s0 = std::min({feature.s0, a, b});
  feature.s1 = std::max({feature.s1, a, b});
  const double mid = 0.5 * (feature.s0 + feature.s1);
  if (mid == 0.0) return;
  // Origin back to the middle: moving it by `mid` along x maps (d_y, d_yaw) to
  // (d_y + mid d_yaw, d_yaw), for the feature's rows and columns (lower triangle).
  frame.pose.x += mid * frame.c;
  frame.pose.y += mid * frame.s;
  feature.s0 -= mid;
  feature.s1 -= mid;
  const Eigen::Index i = 3 + 2 * static_cast<Eigen::Index>(k);
  p_.row(i).head(i) += mid * p_.row(i + 1).head(i);
  if (dim_ > i + 2) {
    p_.col(i).segment(i + 2, dim_ - i - 2) += mid * p_.col(i + 1).segment(i + 2, dim_ - i - 2);
  }
  const double pyy = p_(i, i), pty = p_(i + 1, i), ptt = p_(i + 1, i + 1);
  p_(i, i) = pyy + 2.0 * mid * pty + mid * mid * ptt;
  p_(i + 1, i) = pty + mid * ptt;
}

void LineSlam::add_feature(const ObservedLine& obs) {
  const Eigen::Index i = dim_;
  reserve_state(dim_ + 2);
  const Eigen::Matrix<double, 2, 3> jr = new_feature_jacobian(obs.frame);
  // The new rows against the robot, P(i, 0..2) = J P_rr, and against the features,
  // P(i, k) = J P(robot, k), from the lower triangle's robot columns.
  p_.block<2, 3>(i, 0) = jr * p_robot();
  if (dim_ > 3)
    p_.block(i, 3, 2, dim_ - 3).noalias() = jr * p_.block(3, 0, dim_ - 3, 3).transpose();
  const Eigen::Matrix2d pff = jr * p_robot() * jr.transpose() + obs.cov;
  p_(i, i) = pff(0, 0);
  p_(i + 1, i) = 0.5 * (pff(1, 0) + pff(0, 1));
  p_(i + 1, i + 1) = pff(1, 1);
  dim_ += 2;
  const Pose2 pose = robot_ * obs.frame;
  // The robot's side of the line in the feature's frame: y of the robot in the observed frame.
  const double y = std::sin(obs.frame.yaw) * obs.frame.x - std::cos(obs.frame.yaw) * obs.frame.y;
  frames_.push_back({pose, std::cos(pose.yaw), std::sin(pose.yaw), y < 0.0 ? -1.0 : 1.0});
  MapFeature f;
  f.id = next_id_++;
  f.s0 = obs.s0;
  f.s1 = obs.s1;
  f.observations = 1;
  f.object_observations = obs.object ? 1 : 0;
  map_.features.push_back(f);
  predicted_.emplace_back();
}

bool LineSlam::can_add(const ObservedLine& obs) const {
  return obs.length() >= config_.min_new_length_m && obs.points >= config_.min_new_points;
}

void LineSlam::remove_feature(std::size_t k) {
  // Marginalising a feature out of a Gaussian drops its rows and columns. Of the lower triangle
  // (column-major): in the columns left of it the rows below move up by two; the columns right
  // of it move left by two, each read before it is overwritten. In place: no allocation.
  const auto i = 3 + 2 * static_cast<Eigen::Index>(k);
  const Eigen::Index n = dim_;
  for (Eigen::Index c = 0; c < i; ++c) {
    double* col = p_.col(c).data();
    std::copy(col + i + 2, col + n, col + i);
  }
  for (Eigen::Index c = i; c + 2 < n; ++c) {
    const double* from = p_.col(c + 2).data();
    std::copy(from + c + 2, from + n, p_.col(c).data() + c);
  }
  dim_ -= 2;
  frames_.erase(frames_.begin() + static_cast<std::ptrdiff_t>(k));
  map_.features.erase(map_.features.begin() + static_cast<std::ptrdiff_t>(k));
  predicted_.erase(predicted_.begin() + static_cast<std::ptrdiff_t>(k));
}

void LineSlam::publish() {
  // The features in the world: A ⊕ F, (d_y, d_yaw) = B Ad(F⁻¹) d_A + p_F. The kept cosines and
  // sines are refreshed from the headings (no drift).
  for (std::size_t k = 0; k < frames_.size(); ++k) {
    Frame& fr = frames_[k];
    fr.c = std::cos(fr.pose.yaw);
    fr.s = std::sin(fr.pose.yaw);
    const Eigen::Index i = 3 + 2 * static_cast<Eigen::Index>(k);
    const Eigen::Matrix<double, 2, 3> j = new_feature_jacobian(fr.pose);
    MapFeature& f = map_.features[k];
    f.frame = anchor_ * fr.pose;
    f.cov = j * anchor_cov_ * j.transpose() + p_feature(i);
  }
}

LineSlam::StepReport LineSlam::observe(std::uint64_t scan, MonoTime time,
                                       std::span<const LineSegment> segments) {
  if (!started_) predict_to(anchor_);
  apply_prediction();
  if (frames_.empty()) reanchor();
  StepReport report;
  report.observed = static_cast<int>(segments.size());
  obs_.clear();
  obs_dir_.clear();
  pending_obs_.clear();
  assignments_.assign(segments.size(), Assignment{});
  for (const LineSegment& seg : segments) {
    obs_.push_back(observed_line(seg, config_.segment_heading_sigma_rad));
    obs_dir_.emplace_back(std::cos(obs_.back().frame.yaw), std::sin(obs_.back().frame.yaw));
    pending_obs_.push_back(obs_.back().valid ? 1 : 0);
  }
  predicted_.resize(frames_.size());
  // Strongest observation first: of all remaining observations' best pairings, integrate the
  // most certain (smallest det S), then associate the rest again on the updated state. When
  // nothing of the scan passes the gate yet, the looser ambiguity gate is tried: every pairing
  // seeing the same large error means the robot is off by more than its covariance admits (a
  // rare odometry excursion), and one pairing integrated brings the others back into the gate.
  for (;;) {
    predict_features();
    int chosen = -1;
    Candidate pick;
    const bool recovering = report.matched == 0 && config_.ambiguity_chi2 > config_.gate_chi2;
    for (int pass = 0; pass < (recovering ? 2 : 1) && chosen < 0; ++pass) {
      const double gate = pass == 0 ? config_.gate_chi2 : config_.ambiguity_chi2;
      for (std::size_t o = 0; o < obs_.size(); ++o) {
        if (!pending_obs_[o]) continue;
        const Candidate c = associate(o, gate);
        if (c.feature < 0) continue;
        if (chosen < 0 || c.det_s < pick.det_s) {
          chosen = static_cast<int>(o);
          pick = c;
        }
      }
    }
    if (chosen < 0) break;
    const auto o = static_cast<std::size_t>(chosen);
    integrate(obs_[o], pick);
    pending_obs_[o] = 0;
    Assignment& a = assignments_[o];
    a.outcome = Outcome::kMatched;
    a.feature_id = map_.features[static_cast<std::size_t>(pick.feature)].id;
    a.overlap_m = pick.overlap;
    a.mahalanobis2 = pick.d2;
    ++report.matched;
    report.nis += pick.d2;
  }
  // What is left had no compatible, overlapping feature. Just outside the gate: ambiguous, so
  // rejected — unless the only feature there was seen once and is shorter: that one sighting
  // gave the robot no information, so it is removed exactly, and the longer sighting becomes the
  // feature (kReplacing). Otherwise a new feature if long enough and well supported, or
  // rejected. (All are judged against the map before this scan's new features.)
  const double loose = std::max(config_.ambiguity_chi2, config_.gate_chi2);
  replaced_.clear();
  if (config_.replace_single_sightings) {
    for (std::size_t o = 0; o < obs_.size(); ++o) {
      if (!pending_obs_[o] || !can_add(obs_[o])) continue;
      const Candidate c = associate(o, loose);
      if (c.feature < 0) continue;
      const MapFeature& seen = map_.features[static_cast<std::size_t>(c.feature)];
      if (seen.observations != 1 || !(obs_[o].length() > seen.length())) continue;
      const int only[] = {c.feature};
      if (associate(o, loose, only).feature >= 0) continue;  // another feature is there too
      pending_obs_[o] = kReplacing;
      replaced_.push_back(c.feature);
    }
  }
  for (std::size_t o = 0; o < obs_.size(); ++o) {
    if (pending_obs_[o] != 1) continue;
    const Candidate c = associate(o, loose, replaced_);
    if (c.feature < 0) continue;
    pending_obs_[o] = 0;
    Assignment& a = assignments_[o];
    a.outcome = Outcome::kAmbiguous;
    a.feature_id = map_.features[static_cast<std::size_t>(c.feature)].id;
    a.overlap_m = c.overlap;
    a.mahalanobis2 = c.d2;
    ++report.ambiguous;
    ++report.rejected;
  }
  std::sort(replaced_.begin(), replaced_.end(), std::greater<>());
  replaced_.erase(std::unique(replaced_.begin(), replaced_.end()), replaced_.end());
  for (const int k : replaced_) remove_feature(static_cast<std::size_t>(k));
  report.replaced = static_cast<int>(replaced_.size());
  map_.replaced += replaced_.size();
  for (std::size_t o = 0; o < obs_.size(); ++o) {
    if (assignments_[o].outcome != Outcome::kRejected) continue;
    const ObservedLine& obs = obs_[o];
    if (pending_obs_[o] != 0 && can_add(obs)) {
      add_feature(obs);
      assignments_[o].outcome = Outcome::kAdded;
      assignments_[o].feature_id = map_.features.back().id;
      ++report.added;
    } else {
      ++report.rejected;
    }
  }
  publish();
  PathPose pp;
  pp.scan = scan;
  pp.time = time;
  pp.estimate = pose();
  pp.odometry = odometry_;
  pp.cov = pose_cov();
  map_.path.push_back(pp);
  map_.observations += static_cast<std::uint64_t>(report.observed);
  map_.matched += static_cast<std::uint64_t>(report.matched);
  map_.added += static_cast<std::uint64_t>(report.added);
  map_.rejected += static_cast<std::uint64_t>(report.rejected);
  return report;
}

namespace {
bool mostly_object(const MapFeature& f) { return 2 * f.object_observations > f.observations; }
}  // namespace

LineMap confirmed_features(const LineMap& map, int min_observations) {
  LineMap out = map;
  std::erase_if(out.features, [&](const MapFeature& f) {
    return f.observations < min_observations || mostly_object(f);
  });
  return out;
}

std::size_t object_features(const LineMap& map, int min_observations) {
  return static_cast<std::size_t>(std::count_if(
      map.features.begin(), map.features.end(),
      [&](const MapFeature& f) { return f.observations >= min_observations && mostly_object(f); }));
}

}  // namespace yawscan::core::map2d
