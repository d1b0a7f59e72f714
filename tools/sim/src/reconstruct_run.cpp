#include "yawscan/sim/reconstruct_run.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "yawscan/drivers/can/base_frames.hpp"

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

double yaw_of(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

// A command's speed in the frame's unit (mm/s, mrad/s), saturated; NaN: 0.
std::int16_t milli(double v) {
  if (!std::isfinite(v)) return 0;
  return std::int16_t(std::clamp(std::lround(v * 1000.0), -32767L, 32767L));
}

// The sonar ring's ranges at `pose` and time `t_s` as the base sends them (SonarFrames, three
// ranges each, mm; kNoEcho where none) and the daemon decodes them (m; NaN: no echo).
std::vector<double> sonar_ranges(const BaseSimConfig& base, const Eigen::Isometry3d& pose,
                                 double t_s, std::uint8_t& seq) {
  namespace can = drivers::can;
  const core::MonoTime now = core::mono_from_ns(std::int64_t(std::llround(t_s * 1e9)));
  std::vector<double> ranges(std::size_t(std::max(base.sonars, 0)),
                             std::numeric_limits<double>::quiet_NaN());
  for (int first = 0; first < base.sonars; first += int(can::SonarFrame::kPerFrame)) {
    can::SonarFrame f;
    f.first = std::uint8_t(first);
    for (std::size_t k = 0; k < can::SonarFrame::kPerFrame; ++k) {
      const int i = first + int(k);
      const std::optional<double> r =
          i < base.sonars ? cast_sonar(base, pose, i, now) : std::nullopt;
      f.ranges_mm[k] = r ? std::uint16_t(std::clamp(std::lround(*r * 1000.0), 0L, 65534L))
                         : can::SonarFrame::kNoEcho;
    }
    f.seq = seq++;
    const auto got = can::decode_sonar(can::encode(f, base.sonar_id));
    if (!got) continue;
    for (std::size_t k = 0; k < can::SonarFrame::kPerFrame; ++k) {
      const std::size_t i = std::size_t(got->first) + k;
      if (i < ranges.size() && got->ranges_mm[k] != can::SonarFrame::kNoEcho)
        ranges[i] = got->ranges_mm[k] * 1e-3;
    }
  }
  return ranges;
}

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
                                  const std::function<void(const ScanRecord&)>& on_scan,
                                  const std::function<void(const core::Cloud&)>& on_cloud) {
  const world::World& w = caster.world();
  Pose2 truth{w.start.x(), w.start.y(), w.start.z()}, odom = truth;
  ReconstructRun run;
  double t = 0.0;
  // The base's sonar ring, cast in the world (its people where they are at the time).
  BaseSimConfig base = config.base;
  base.sonar_rim_m =
      loop.config().hex_map.robot_radius_m;  // on the rim of the robot the grid plans
  base.sonar_range = [&caster](const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_m,
                               core::MonoTime at) -> std::optional<double> {
    const auto hit = caster.cast(o, d, max_m, core::to_seconds(at.time_since_epoch()));
    return hit ? std::optional<double>(hit->range_m) : std::nullopt;
  };
  std::vector<double> sonar;  // the latest ranges, as decoded from the base's frames
  double sonar_due = 0.0;
  std::uint8_t sonar_seq = 0, command_seq = 0;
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
    rec.path_before_m = run.path_m;
    rec.step = loop.add_scan(seen);
    rec.registered = rec.step.pose;
    t += scan_duration_s(config.scan);
    const bool done = rec.step.done;
    const std::vector<Eigen::Vector2d> path = rec.step.path;
    run.scans.push_back(std::move(rec));
    if (on_scan) on_scan(run.scans.back());
    if (on_cloud && !loop.model().empty()) on_cloud(loop.model().back());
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
    // reads it); then the scanner's line, and a scan finished meanwhile may move the belief.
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
      // The robot driving at a person: they are ahead of it, within its width, and its motion
      // closed on them at least as much as theirs did this period (the simulated people do not
      // look: walking into the robot is theirs).
      const Eigen::Vector2d u(std::cos(truth.yaw), std::sin(truth.yaw));
      for (std::size_t i = 0; i < w.people.size() && forward > 0.0; ++i) {
        const Eigen::Vector2d d = w.person_at(i, t) - Eigen::Vector2d(truth.x, truth.y);
        const double across = std::abs(d.x() * u.y() - d.y() * u.x());
        // A person whose centre is within the robot's footprint walked onto it: the robot meets
        // anyone it drives at at its rim first.
        if (d.dot(u) <= 0.0 || across >= base.sonar_rim_m || d.norm() < base.sonar_rim_m) continue;
        const Eigen::Vector2d toward = d.normalized();
        const double robot_closing = driven * u.dot(toward);
        const double person_closing = -(w.person_at(i, t) - w.person_at(i, t - period)).dot(toward);
        if (robot_closing >= person_closing)
          run.closest_person_m = std::min(run.closest_person_m, d.norm());
      }
      const double line_t = t;  // the line measured where this period's motion ended
      if (!config.scan_while_driving) return;
      if (line_truth.empty()) scan_start = line_t;
      const double floor = w.floor_z({truth.x, truth.y});
      line_truth.push_back(planar(truth.x, truth.y, floor, truth.yaw));
      line_odom.push_back(planar(odom.x, odom.y, floor, odom.yaw));
      if (int(line_truth.size()) < config.drive_scan.lines) return;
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
      if (made.localisation.tried && made.localisation.registered)
        correction = made.localisation.pose * made.odometry.inverse();
      if (on_cloud) on_cloud(core::reconstruct::transformed(placed, correction));
      if (!made.localisation.tried) return;
      run.localisations.push_back(std::move(made));
    };
    // The follower's commands, one per line period, over CAN to the base; the base's sonar
    // frames back at its rate.
    core::reconstruct::FollowerConfig fc = config.follower;
    fc.period_s = period;
    fc.max_speed_m_s = config.speed_m_s;
    fc.max_turn_rad_s = config.turn_rad_s;
    fc.sonars = base.sonars;
    fc.sonar_rim_m = base.sonar_rim_m;
    fc.half_width_m = base.sonar_rim_m - 0.5 * loop.config().hex_map.cell_m;
    const auto believed = [&] {
      const Eigen::Isometry3d belief = correction * planar(odom.x, odom.y, 0.0, odom.yaw);
      return core::Pose2{belief.translation().x(), belief.translation().y(), yaw_of(belief)};
    };
    // Follows `way`; true when it reached its end. `leg`: the step's path (blocked, it waits and
    // plans round, or gives the leg up); else a retreat (blocked, it stops there).
    const auto follow = [&](std::vector<Eigen::Vector2d> way, bool leg) {
      core::reconstruct::PathFollower follower(fc);
      double length = 0.0;
      for (std::size_t i = 1; i < way.size(); ++i) length += (way[i] - way[i - 1]).norm();
      follower.follow(std::move(way));
      double blocked_for = 0.0;
      int replans = 0;
      // A leg takes its length at the top speed and its turns; far longer means the follower never
      // gets there (a safety stop: then the robot scans where it stands).
      const double leg_limit_s = t + 600.0 + 10.0 * length / std::max(config.speed_m_s, 1e-3);
      for (bool was_blocked = false;;) {
        if (t > leg_limit_s) {
          const core::Pose2 at = believed();
          if (leg) {
            ++run.legs_cut;
            loop.abandon_leg({at.x_m, at.y_m}, follower.next_waypoint());
          }
          return false;
        }
        if (t >= sonar_due) {
          sonar_due = t + 1.0 / config.base.sonar_hz;
          sonar =
              sonar_ranges(base, planar(truth.x, truth.y, w.floor_z({truth.x, truth.y}), truth.yaw),
                           t, sonar_seq);
        }
        const core::Pose2 at = believed();
        core::reconstruct::FollowCommand c = follower.command(at, sonar);
        if (c.state == core::reconstruct::FollowState::kArrived) return true;
        const bool blocked = c.state == core::reconstruct::FollowState::kBlocked;
        if (blocked && !was_blocked) ++run.sonar_stops;
        was_blocked = blocked;
        blocked_for = blocked ? blocked_for + period : 0.0;
        if (blocked) run.blocked_s += period;
        if (blocked && blocked_for >= config.wait_s) {
          if (!leg) return false;
          const Eigen::Vector2d from(at.x_m, at.y_m);
          if (replans >= config.max_replans) loop.abandon_leg(from, follower.next_waypoint());
          auto round = replans < config.max_replans
                           ? loop.replan(from, follower.next_waypoint(), c.obstacles)
                           : std::nullopt;
          if (!round) {
            ++run.legs_cut;
            return false;
          }
          ++replans;
          ++run.replans;
          follower.follow(std::move(*round));
          blocked_for = 0.0;
        }
        const auto command = drivers::can::decode_velocity(drivers::can::encode(
            drivers::can::VelocityCommand{milli(c.v_m_s), milli(c.omega_rad_s), command_seq++,
                                          c.state == core::reconstruct::FollowState::kBlocked
                                              ? std::uint8_t(0)
                                              : drivers::can::VelocityCommand::kDrive},
            config.base.command_id));
        const bool drive = command && (command->flags & drivers::can::VelocityCommand::kDrive);
        move(drive ? command->omega_mrad_s * 1e-3 * period : 0.0,
             drive ? command->v_mm_s * 1e-3 * period : 0.0);
      }
    };
    // Given up before it got anywhere (every way out blocked: wedged under a desk, say), the
    // robot backs out the way it came before the next scan, rather than scan there again.
    if (!follow(path, true) && !path.empty()) {
      const core::Pose2 at = believed();
      const Eigen::Vector2d here(at.x_m, at.y_m);
      if ((here - path.front()).norm() < config.retreat_if_m) {
        const std::vector<Eigen::Vector2d> back = loop.retreat(here, config.retreat_m);
        if (!back.empty()) {
          ++run.retreats;
          follow(back, false);
        }
      }
    }
  }
  run.time_s = t;
  return run;
}

}  // namespace yawscan::sim
