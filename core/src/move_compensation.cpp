// MoveCompensator (see header).
#include "yawscan/core/move_compensation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace yawscan::core {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr float kTwoPiF = static_cast<float>(kTwoPi);  // above 2 pi: the first float not below

int severity(PoseLookup s) {
  switch (s) {
    case PoseLookup::kInterpolated:
      return 0;
    case PoseLookup::kExtrapolated:
      return 1;
    default:
      return 2;
  }
}

}  // namespace

MoveCompensator::MoveCompensator(MoveCompensationConfig config) : config_(config) {}

void MoveCompensator::update_directions(const LineBeams& line) {
  const std::size_t n = std::min(line.range_m.size(), kMaxBeams);
  if (n == dirs_count_ && line.start_rad == dirs_start_ && line.step_rad == dirs_step_) return;
  for (std::size_t i = 0; i < n; ++i) {
    dirs_[i] = beam_direction(config_.mount.pattern,
                              line.start_rad + static_cast<double>(i) * line.step_rad);
  }
  dirs_count_ = n;
  dirs_start_ = line.start_rad;
  dirs_step_ = line.step_rad;
}

LineResult MoveCompensator::project(const LineBeams& line, const AngleHistory& drive,
                                    const PoseBuffer& poses, std::span<CloudPoint> out) {
  LineResult r;
  const std::size_t n = std::min(
      {line.range_m.size(), line.intensity.size(), line.time.size(), out.size(), kMaxBeams});
  // The time span of the beams that will become points.
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) {
    const double range = static_cast<double>(line.range_m[i]);
    if (!(range >= config_.min_range_m && range <= config_.max_range_m)) continue;
    const MonoTime t = line.time[i];
    if (!any || t < r.t_min) r.t_min = t;
    if (!any || t > r.t_max) r.t_max = t;
    any = true;
  }
  r.out_of_range = 0;
  if (!any) {
    r.out_of_range = n;
    return r;
  }
  // Knots over [t_min, t_max]. None for pose_at() until they are all made.
  knot_count_ = 0;
  const double span_ns = static_cast<double>((r.t_max - r.t_min).count());
  const double spacing = static_cast<double>(config_.knot_spacing.count());
  std::size_t k = static_cast<std::size_t>(std::ceil(span_ns / spacing)) + 1;
  k = std::clamp<std::size_t>(k, 2, kMaxKnots);
  knot_t0_ = r.t_min;
  knot_dt_ns_ = span_ns > 0 ? span_ns / static_cast<double>(k - 1) : 1.0;
  // world_from_lms = pose * drive mount * turn * LMS offset, by hand: with Q = pose * mount (3x3),
  // its rotation is Q Rz(angle) and its translation Q Rz lms + pose * mount translation. (Eigen's
  // Transform products and AngleAxis, not inlined at -O2, took a tenth of project().)
  const Eigen::Matrix3d mount_r = config_.mount.drive_in_base.linear();
  const Eigen::Vector3d mount_t = config_.mount.drive_in_base.translation();
  const Eigen::Vector3d& lms = config_.mount.lms_in_drive;
  for (std::size_t j = 0; j < k; ++j) {
    const MonoTime t =
        r.t_min + Nanos{static_cast<std::int64_t>(std::llround(knot_dt_ns_ * double(j)))};
    const auto angle = drive.angle_at(t);
    if (!angle) {
      r.status = LineStatus::kNoDrive;
      return r;
    }
    const PoseAt pose = poses.at(t);
    if (severity(pose.status) > severity(r.pose_status)) r.pose_status = pose.status;
    r.pose_gap = std::max(r.pose_gap, pose.gap);
    if (!pose.ok()) {
      r.status = LineStatus::kNoPose;
      return r;
    }
    Knot& knot = knots_[j];
    const double c = std::cos(*angle), s = std::sin(*angle);
    const double lx = c * lms.x() - s * lms.y(), ly = s * lms.x() + c * lms.y(), lz = lms.z();
    const Eigen::Matrix3d pose_r = pose.pose.rotation.toRotationMatrix();
    for (int row = 0; row < 3; ++row) {
      double q[3];
      for (int col = 0; col < 3; ++col) {
        q[col] = pose_r(row, 0) * mount_r(0, col) + pose_r(row, 1) * mount_r(1, col) +
                 pose_r(row, 2) * mount_r(2, col);
      }
      double* w = &knot.world[static_cast<std::size_t>(4 * row)];
      w[0] = c * q[0] + s * q[1];
      w[1] = c * q[1] - s * q[0];
      w[2] = q[2];
      w[3] = q[0] * lx + q[1] * ly + q[2] * lz + pose_r(row, 0) * mount_t.x() +
             pose_r(row, 1) * mount_t.y() + pose_r(row, 2) * mount_t.z() +
             pose.pose.translation[row];
    }
    knot.cos_turn = c;
    knot.sin_turn = s;
    knot.drive_rad = *angle;
    knot.pose = pose.pose;
  }
  for (std::size_t j = 0; j + 1 < k; ++j) {
    Knot& a = knots_[j];
    const Knot& b = knots_[j + 1];
    for (std::size_t e = 0; e < 12; ++e) a.world_step[e] = b.world[e] - a.world[e];
    a.cos_step = b.cos_turn - a.cos_turn;
    a.sin_step = b.sin_turn - a.sin_turn;
    a.drive_step = b.drive_rad - a.drive_rad;
  }
  knot_count_ = k;
  update_directions(line);

  // Per beam: blend the two knots around its time. Theta is wrapped relative to the turn the
  // line starts in (a line spans far less than a turn) instead of by fmod.
  const double bias = config_.mount.range_bias_m;
  const Eigen::Vector3d& lms_offset = config_.mount.lms_in_drive;
  const double per_ns = 1.0 / knot_dt_ns_;
  const double turn_base = kTwoPi * std::floor(knots_[0].drive_rad / kTwoPi);
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double range = static_cast<double>(line.range_m[i]);
    if (!(range >= config_.min_range_m && range <= config_.max_range_m)) {
      ++r.out_of_range;
      continue;
    }
    const double u = static_cast<double>((line.time[i] - knot_t0_).count()) * per_ns;
    const std::size_t j = std::min(static_cast<std::size_t>(u), k - 2);
    const double f = u - static_cast<double>(j);
    const Knot& a = knots_[j];
    const double corrected = range - bias;
    const double qx = corrected * dirs_[i].x(), qy = corrected * dirs_[i].y(),
                 qz = corrected * dirs_[i].z();
    // world = (W_a + f (W_b - W_a)) [q; 1]
    double world[3];
    for (std::size_t row = 0; row < 3; ++row) {
      const double* w = &a.world[4 * row];
      const double* d = &a.world_step[4 * row];
      world[row] = (w[0] + f * d[0]) * qx + (w[1] + f * d[1]) * qy + (w[2] + f * d[2]) * qz +
                   (w[3] + f * d[3]);
    }
    // sensor = the blended turn applied to (LMS offset + q), as the blended turn * LMS offset.
    const double c = a.cos_turn + f * a.cos_step, s = a.sin_turn + f * a.sin_step;
    const double px = lms_offset.x() + qx, py = lms_offset.y() + qy;
    double theta = a.drive_rad + f * a.drive_step - turn_base;
    if (theta < 0.0) theta += kTwoPi;
    if (theta >= kTwoPi) theta -= kTwoPi;
    CloudPoint& p = out[m];
    p.world = Eigen::Vector3f(static_cast<float>(world[0]), static_cast<float>(world[1]),
                              static_cast<float>(world[2]));
    p.sensor =
        Eigen::Vector3f(static_cast<float>(c * px - s * py), static_cast<float>(s * px + c * py),
                        static_cast<float>(lms_offset.z() + qz));
    p.range_m = static_cast<float>(corrected);
    p.theta_rad = static_cast<float>(theta);
    if (p.theta_rad >= kTwoPiF) p.theta_rad = 0.0f;  // just below 2 pi, rounded up to it
    p.phi_rad = static_cast<float>(line.start_rad + static_cast<double>(i) * line.step_rad);
    p.intensity = line.intensity[i];
    p.time = line.time[i];
    p.beam = static_cast<std::uint16_t>(i);
    p.line = 0;
    ++m;
  }
  r.points = m;
  const MonoTime mid = r.t_min + (r.t_max - r.t_min) / 2;
  r.first_pose = knots_[0].pose;
  r.mid_pose = pose_at(mid);
  const double u_mid = std::min(static_cast<double>((mid - knot_t0_).count()) / knot_dt_ns_,
                                static_cast<double>(k - 1));
  const std::size_t j_mid = std::min(static_cast<std::size_t>(u_mid), k - 2);
  r.drive_mid_rad =
      knots_[j_mid].drive_rad + (u_mid - static_cast<double>(j_mid)) *
                                    (knots_[j_mid + 1].drive_rad - knots_[j_mid].drive_rad);
  r.status = m > 0 ? LineStatus::kOk : LineStatus::kEmpty;
  return r;
}

StampedPose MoveCompensator::pose_at(MonoTime t) const {
  if (knot_count_ == 0) return {};
  const double u = std::clamp(static_cast<double>((t - knot_t0_).count()) / knot_dt_ns_, 0.0,
                              static_cast<double>(knot_count_ - 1));
  const std::size_t j = std::min(static_cast<std::size_t>(u), knot_count_ - 2);
  return interpolate(knots_[j].pose, knots_[j + 1].pose, t);
}

}  // namespace yawscan::core
