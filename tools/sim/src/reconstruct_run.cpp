#include "yawscan/sim/reconstruct_run.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace yawscan::sim {

namespace {

Eigen::Isometry3d planar(double x, double y, double z, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

// A waypoint a correction leaves this close is reached.
constexpr double kReaimTolerance_m = 0.1;

double yaw_of(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

// What the assembler makes of a scan made while driving: each line placed by the odometry's pose
// for its time (`odometry[l]`) instead of the true one it was cast from (`truth[l]`).
core::Cloud placed_by_odometry(core::Cloud c, const std::vector<Eigen::Isometry3d>& truth,
                               const std::vector<Eigen::Isometry3d>& odometry) {
  std::vector<Eigen::Isometry3f> moves(truth.size());
  for (std::size_t l = 0; l < truth.size(); ++l)
    moves[l] = (odometry[l] * truth[l].inverse()).cast<float>();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f p = moves[c.line[i]] * Eigen::Vector3f(c.x[i], c.y[i], c.z[i]);
    c.x[i] = p.x();
    c.y[i] = p.y();
    c.z[i] = p.z();
  }
  for (std::size_t l = 0; l < c.track.size() && l < odometry.size(); ++l) {
    c.track[l].rotation = Eigen::Quaterniond(odometry[l].linear()).normalized();
    c.track[l].translation = odometry[l].translation();
  }
  const Eigen::Isometry3d& middle = odometry[odometry.size() / 2];  // moving_scan()'s origin
  c.origin.rotation = Eigen::Quaterniond(middle.linear()).normalized();
  c.origin.translation = middle.translation();
  return c;
}

StaticScanConfig lms_scan(int lines, int beams) {
  StaticScanConfig c;
  c.mount = default_mount();
  c.lines = lines;
  c.beams = beams;
  c.line_period_s = lms_line_period_s(c.beams);
  return c;
}

}  // namespace

StaticScanConfig reconstruction_scan() { return lms_scan(720, 361); }

StaticScanConfig driving_scan() { return lms_scan(360, 181); }

void span_walls(core::reconstruct::ReconstructionConfig& loop, const world::World& world,
                double margin_m) {
  Eigen::AlignedBox2d bounds;
  for (const auto& wall : world.walls)
    for (const auto& p : wall.polyline) bounds.extend(p);
  if (bounds.isEmpty()) return;
  loop.grid_min = bounds.min() - Eigen::Vector2d::Constant(margin_m);
  loop.grid_max = bounds.max() + Eigen::Vector2d::Constant(margin_m);
}

void match_scan(core::reconstruct::HexMapConfig& hex, const StaticScanConfig& scan) {
  hex.line_step_rad = core::turn_per_scan_rad(scan.mount.pattern) / std::max(1, scan.lines);
  hex.beam_step_rad = std::numbers::pi / std::max(1, scan.beams - 1);
}

ReconstructRun run_reconstruction(const world::RayCaster& caster,
                                  core::reconstruct::Reconstruction& loop,
                                  const ReconstructRunConfig& config,
                                  const std::function<void(const ScanRecord&)>& on_scan) {
  const world::World& w = caster.world();
  Pose2 truth{w.start.x(), w.start.y(), w.start.z()}, odom = truth;
  ReconstructRun run;
  double t = 0.0;
  for (std::uint32_t k = 0;; ++k) {
    const double z = w.floor_z({truth.x, truth.y});
    const Eigen::Isometry3d true_pose = planar(truth.x, truth.y, z, truth.yaw);
    const Eigen::Isometry3d odom_pose = planar(odom.x, odom.y, z, odom.yaw);
    world::BeamModel beams({}, config.seed + k);
    StaticScanConfig sc = config.scan;
    sc.time_s = t;
    StaticScan s = static_scan(caster, beams, sc, true_pose);
    s.cloud.index = k;
    // What the robot knows: the same scan, placed by its odometry.
    const core::Cloud seen =
        core::reconstruct::transformed(s.cloud, odom_pose * true_pose.inverse());
    ScanRecord rec;
    rec.truth = true_pose;
    rec.odometry = odom_pose;
    rec.time_s = t;
    rec.step = loop.add_scan(seen);
    rec.registered = rec.step.pose;
    t += scan_duration_s(config.scan);
    const bool done = rec.step.done;
    const std::vector<Eigen::Vector2d> path = rec.step.path;
    run.scans.push_back(std::move(rec));
    if (on_scan) on_scan(run.scans.back());
    if (done) {
      run.stop_reason = run.scans.back().step.stop_reason;
      run.stopped_by_itself = run.stop_reason == core::reconstruct::StopReason::kNoOpenTree;
      break;
    }
    // Drive the path, planned in the registered frame, line period by line period: each leg
    // from where the robot believes it is (its odometry, corrected by the last accepted
    // registration), executed on the true pose.
    Eigen::Isometry3d correction = run.scans.back().registered * odom_pose.inverse();
    const int after_scan = run.scans.back().step.scan;
    const double period = config.drive_scan.line_period_s;
    std::vector<Eigen::Isometry3d> line_truth, line_odom;
    double scan_start = t;
    // One line period of motion: `turn` (rad) on the spot or `forward` (m, as the odometry
    // reads it); then the scanner's line. True when a scan finished meanwhile moved the belief.
    const auto move = [&](double turn, double forward) {
      truth.yaw += turn;
      odom.yaw += turn;
      const double driven = forward / (1.0 + config.odometry_scale_error);
      truth.x += driven * std::cos(truth.yaw);
      truth.y += driven * std::sin(truth.yaw);
      truth.yaw -= config.odometry_yaw_error_rad_m * driven;  // the heading drifts unseen
      odom.x += forward * std::cos(odom.yaw);
      odom.y += forward * std::sin(odom.yaw);
      run.path_m += driven;
      t += period;
      const double line_t = t;  // the line measured where this period's motion ended
      if (!config.scan_while_driving) return false;
      if (line_truth.empty()) scan_start = line_t;
      const double floor = w.floor_z({truth.x, truth.y});
      line_truth.push_back(planar(truth.x, truth.y, floor, truth.yaw));
      line_odom.push_back(planar(odom.x, odom.y, floor, odom.yaw));
      if (int(line_truth.size()) < config.drive_scan.lines) return false;
      // Seeded apart from the stops' scans.
      world::BeamModel drive_beams({},
                                   config.seed + 1000003u * (1u + std::uint32_t(run.drive_scans)));
      StaticScanConfig drive = config.drive_scan;
      drive.time_s = scan_start;
      core::Cloud placed = placed_by_odometry(
          moving_scan(caster, drive_beams, drive, line_truth).cloud, line_truth, line_odom);
      placed.index = std::uint64_t(run.drive_scans++);
      const std::size_t middle = line_truth.size() / 2;  // the scan's origin
      LocalisationRecord made{after_scan, line_truth[middle], line_odom[middle],
                              scan_start + double(middle) * period, loop.localise(placed)};
      line_truth.clear();
      line_odom.clear();
      if (!made.localisation.tried) return false;
      const bool corrected = made.localisation.registered;
      if (corrected) correction = made.localisation.pose * made.odometry.inverse();
      run.localisations.push_back(std::move(made));
      return corrected;
    };
    const double turn_step = config.turn_rad_s * period, forward_step = config.speed_m_s * period;
    for (std::size_t i = 1; i < path.size(); ++i) {
      // After a correction the waypoint is aimed at again from the corrected belief, unless that
      // leaves it within kReaimTolerance (rather than turning round for the last centimetres).
      bool again = true;
      for (double tolerance = 1e-6; again; tolerance = kReaimTolerance_m) {
        again = false;
        const Eigen::Isometry3d belief = correction * planar(odom.x, odom.y, 0.0, odom.yaw);
        const Eigen::Vector2d d = path[i] - belief.translation().head<2>();
        const double len = d.norm();
        if (len < tolerance) break;
        const double turn =
            std::remainder(std::atan2(d.y(), d.x()) - yaw_of(belief), 2.0 * std::numbers::pi);
        for (double left = turn; std::abs(left) > 1e-12 && !again;) {
          const double a = std::clamp(left, -turn_step, turn_step);
          left -= a;
          again = move(a, 0.0);
        }
        for (double left = len; left > 1e-12 && !again;) {
          const double f = std::min(left, forward_step);
          left -= f;
          again = move(0.0, f);
        }
      }
    }
  }
  run.time_s = t;
  return run;
}

}  // namespace yawscan::sim
