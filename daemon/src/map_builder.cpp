// MapBuilder (see header).
#include "yawscan/daemon/map_builder.hpp"

#include <algorithm>
#include <limits>

#include <numbers>

namespace yawscan::daemon {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

core::map2d::VirtualScanConfig virtual_scan_config(const config::Map2dConfig& m) {
  core::map2d::VirtualScanConfig v;
  v.min_z_m = m.min_z_m;
  v.max_z_m = m.max_z_m;
  v.min_range_m = m.min_range_m;
  v.max_range_m = m.max_range_m;
  v.sigma_range_m = m.sigma_range_m;
  v.sigma_bearing_rad = m.sigma_bearing_deg * std::numbers::pi / 180.0;
  v.sigma_motion_m = m.sigma_motion_m;
  v.max_tilt_change_rad = m.max_tilt_change_deg * std::numbers::pi / 180.0;
  switch (m.virtual_scan) {
    case config::VirtualScanName::kFarthest:
      return v;
    case config::VirtualScanName::kNearest:
      return core::map2d::nearest_config(v);
    case config::VirtualScanName::kSlice:
      return core::map2d::slice_config(v);
  }
  return v;
}

}  // namespace

MapBuilderOptions map_builder_options(const config::YawscanConfig& config) {
  const config::Map2dConfig& m = config.map2d;
  MapBuilderOptions o;
  o.virtual_scan = virtual_scan_config(m);
  o.lines.circular = true;  // virtual scans are 360 deg
  o.slam.odometry.wheelbase_m = m.wheelbase_m > 0.0 ? m.wheelbase_m : config.base.track_m;
  o.slam.odometry.k_left = m.wheel_noise_m2_per_m;
  o.slam.odometry.k_right = m.wheel_noise_m2_per_m;
  o.slam.odometry.k_tilt_m2_per_rad = m.step_noise_m2_per_rad;
  o.slam.odometry.tilt_deadband_rad = m.tilt_deadband_deg * std::numbers::pi / 180.0;
  o.slam.segment_heading_sigma_rad = m.segment_heading_sigma_deg * std::numbers::pi / 180.0;
  o.slam.faces_have_sides = m.faces_have_sides;
  o.keep_scans = m.overlay_scans;
  o.min_observations = m.min_observations;
  o.virtual_scan.farthest_band_sigmas = m.farthest_band_sigmas;
  o.virtual_scan.farthest_min_top_m = m.farthest_min_top_m;
  o.virtual_scan.farthest_drop_overhangs = m.farthest_drop_overhangs;
  return o;
}

void slam_track(const core::Cloud& cloud, std::vector<core::map2d::Pose2>& poses,
                std::vector<Eigen::Vector2d>& tilt) {
  poses.clear();
  tilt.clear();
  poses.reserve(cloud.track.size());
  tilt.reserve(cloud.track.size());
  for (const core::StampedPose& p : cloud.track) {
    poses.push_back(core::map2d::planar(p));
    tilt.push_back(core::map2d::tilt(p));
  }
}

std::size_t MapBuilder::tentative() const {
  const auto& f = slam_.map().features;
  return static_cast<std::size_t>(std::count_if(f.begin(), f.end(), [&](const auto& x) {
    return x.observations < options_.min_observations;
  }));
}

MapBuilder::MapBuilder(MapBuilderOptions options)
    : options_(std::move(options)), slam_(options_.slam) {}

MapStep MapBuilder::add_cloud(const core::Cloud& cloud) {
  const auto t0 = std::chrono::steady_clock::now();
  core::map2d::make_virtual_scan(cloud, options_.virtual_scan, scratch_);
  slam_track(cloud, track_, tilt_);
  const double virtual_ms = ms_since(t0);
  MapStep step = add_scan(scratch_, track_, tilt_);
  step.extract_ms += virtual_ms;
  max_step_ms_ = std::max(max_step_ms_, step.extract_ms + step.slam_ms);  // with the virtual scan
  return step;
}

MapStep MapBuilder::add_scan(const core::map2d::Scan2& scan,
                             std::span<const core::map2d::Pose2> odometry,
                             std::span<const Eigen::Vector2d> tilt) {
  MapStep step;
  step.scan = scan.index;
  step.points = scan.points.size();
  auto t0 = std::chrono::steady_clock::now();
  const std::vector<core::map2d::LineSegment> segments =
      core::map2d::extract_lines(scan.points, options_.lines);
  step.segments = segments.size();
  step.extract_ms = ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  const bool tilted = tilt.size() == odometry.size() && !tilt.empty();
  const Eigen::Vector2d unknown =
      Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < odometry.size(); ++i) {
    slam_.predict_to(odometry[i], tilted ? tilt[i] : unknown);
  }
  slam_.predict_to(scan.odometry, tilted ? tilt.back() : unknown);
  const auto report = slam_.observe(scan.index, scan.time, segments);
  step.slam_ms = ms_since(t0);
  step.matched = report.matched;
  step.added = report.added;
  step.rejected = report.rejected;
  if (options_.keep_scans) scans_.push_back(scan);
  ++added_;
  max_step_ms_ = std::max(max_step_ms_, step.extract_ms + step.slam_ms);
  return step;
}

}  // namespace yawscan::daemon
