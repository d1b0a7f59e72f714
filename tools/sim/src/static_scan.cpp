#include "yawscan/sim/static_scan.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace yawscan::sim {

core::ScannerMount default_mount() {
  core::ScannerMount m;
  m.drive_in_base.translation() = Eigen::Vector3d(0.1, 0.0, 0.55);
  m.lms_in_drive = Eigen::Vector3d(0.0, 0.0, 0.1);
  return m;
}

double lms_line_period_s(int beams) {
  const int revolutions = std::max(1, int(std::lround((beams - 1) / 180.0)));
  return revolutions / 75.0;
}

double scan_duration_s(const StaticScanConfig& config) {
  return config.lines * config.line_period_s;
}

namespace {

core::StampedPose stamped(const Eigen::Isometry3d& pose, double t) {
  core::StampedPose p;
  p.rotation = Eigen::Quaterniond(pose.linear()).normalized();
  p.translation = pose.translation();
  p.time = core::mono_from_ns(std::int64_t(std::llround(t * 1e9)));
  return p;
}

// Line l cast from base_pose(l); the cloud's origin `origin`.
template <typename PoseOfLine>
StaticScan scan_lines(const world::RayCaster& caster, world::BeamModel& beams,
                      const StaticScanConfig& config, const PoseOfLine& base_pose_of,
                      const core::StampedPose& origin) {
  StaticScan out;
  core::Cloud& c = out.cloud;
  c.pattern = config.mount.pattern;
  c.mount = config.mount;
  c.origin = origin;
  c.reserve(std::size_t(config.lines) * std::size_t(config.beams), std::size_t(config.lines));
  out.dynamic.reserve(c.capacity());
  const double turn = core::turn_per_scan_rad(config.mount.pattern);
  const double max_range = beams.config().max_range_m;
  for (int l = 0; l < config.lines; ++l) {
    const double drive = turn * l / config.lines;
    const double t = config.time_s + l * config.line_period_s;
    const Eigen::Isometry3d& base_pose = base_pose_of(l);
    for (int b = 0; b < config.beams; ++b) {
      const double beam = std::numbers::pi * b / std::max(1, config.beams - 1);
      const core::BeamRay ray = core::beam_in_base(config.mount, drive, beam);
      const Eigen::Vector3d o = base_pose * ray.origin;
      const Eigen::Vector3d d = base_pose.linear() * ray.direction;
      // The footprint's extra rays towards the neighbouring beams of the fan.
      const Eigen::Vector3d across =
          base_pose.linear() *
          (core::beam_in_base(config.mount, drive, beam + 1e-3).direction - ray.direction)
              .normalized();
      const auto r = beams.measure(caster, o, d, t, across);
      if (!r || r->range_m < config.min_range_m || r->range_m > max_range) continue;
      core::CloudPoint p;
      p.range_m = float(r->range_m);
      p.theta_rad = float(drive);
      p.phi_rad = float(beam);
      p.intensity = float(r->intensity);
      p.sensor = core::point_in_drive(config.mount, drive, beam, r->range_m).cast<float>();
      p.world = (o + r->range_m * d).cast<float>();
      p.time = core::mono_from_ns(std::int64_t(std::llround(t * 1e9)));
      p.line = std::uint32_t(l);
      p.beam = std::uint16_t(b);
      if (c.push(p)) out.dynamic.push_back(r->dynamic);
    }
    c.push_track(stamped(base_pose, t));
  }
  return out;
}

}  // namespace

StaticScan static_scan(const world::RayCaster& caster, world::BeamModel& beams,
                       const StaticScanConfig& config, const Eigen::Isometry3d& base_pose) {
  return scan_lines(
      caster, beams, config, [&](int) -> const Eigen::Isometry3d& { return base_pose; },
      stamped(base_pose, config.time_s));
}

StaticScan moving_scan(const world::RayCaster& caster, world::BeamModel& beams,
                       const StaticScanConfig& config,
                       const std::vector<Eigen::Isometry3d>& line_poses) {
  StaticScanConfig c = config;
  c.lines = int(line_poses.size());
  if (line_poses.empty()) return {};
  return scan_lines(
      caster, beams, c,
      [&](int l) -> const Eigen::Isometry3d& { return line_poses[std::size_t(l)]; },
      stamped(line_poses[line_poses.size() / 2], c.time_s + (c.lines / 2) * c.line_period_s));
}

}  // namespace yawscan::sim
