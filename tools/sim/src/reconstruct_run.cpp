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

}  // namespace

StaticScanConfig reconstruction_scan() {
  StaticScanConfig c;
  c.mount = default_mount();
  c.lines = 720;
  c.beams = 361;
  c.line_period_s = lms_line_period_s(c.beams);
  return c;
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
    // Drive the path, planned in the registered frame: each leg as the robot believes it is
    // (registered pose plus odometry since), executed on the true pose.
    const Eigen::Isometry3d reg = run.scans.back().registered;
    Pose2 belief{reg.translation().x(), reg.translation().y(),
                 std::atan2(reg.linear()(1, 0), reg.linear()(0, 0))};
    for (std::size_t i = 1; i < path.size(); ++i) {
      const Eigen::Vector2d d = path[i] - Eigen::Vector2d(belief.x, belief.y);
      const double len = d.norm();
      if (len < 1e-6) continue;
      const double turn = std::remainder(std::atan2(d.y(), d.x()) - belief.yaw, 2.0 * M_PI);
      // The commands: turn, then go `len`; the odometry measures them with its errors.
      truth.yaw += turn;
      const double driven = len / (1.0 + config.odometry_scale_error);  // odometry reads len
      truth.x += driven * std::cos(truth.yaw);
      truth.y += driven * std::sin(truth.yaw);
      truth.yaw -= config.odometry_yaw_error_rad_m * driven;  // the heading drifts unseen
      odom.yaw += turn;
      odom.x += len * std::cos(odom.yaw);
      odom.y += len * std::sin(odom.yaw);
      belief.yaw += turn;
      belief.x = path[i].x();
      belief.y = path[i].y();
      run.path_m += driven;
      t += std::abs(turn) / config.turn_rad_s + driven / config.speed_m_s;
    }
  }
  run.time_s = t;
  return run;
}

}  // namespace yawscan::sim
