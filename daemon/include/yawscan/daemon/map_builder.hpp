// The 2D mapping path of paper 001 as one step per scan, without threads: a finished 3D scan
// becomes a virtual 2D scan (core/map2d/virtual_scan), its line segments (line_extraction) are
// integrated by the line-feature EKF SLAM (line_slam) after the odometry since the previous scan
// (the 3D scan's pose track: one pose per LMS line). The daemon's mapper thread, `yawscanctl
// map2d` (replayed sessions, CARMEN logs) and the benchmarks all drive this one class.
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <vector>

#include "yawscan/config/sections.hpp"
#include "yawscan/core/cloud.hpp"
#include "yawscan/core/map2d/line_extraction.hpp"
#include "yawscan/core/map2d/line_slam.hpp"
#include "yawscan/core/map2d/virtual_scan.hpp"

namespace yawscan::daemon {

struct MapBuilderOptions {
  core::map2d::VirtualScanConfig virtual_scan;
  core::map2d::LineExtractionConfig lines;
  core::map2d::LineSlamConfig slam;
  bool keep_scans = true;    // keep every scan (the overlay in map.svg / map.png)
  int min_observations = 2;  // published(): features seen at least this often
};

// The options a configuration asks for (map2d.*, base.track_m as the default wheelbase).
MapBuilderOptions map_builder_options(const config::YawscanConfig& config);

// A cloud's pose track as the SLAM takes it: the planar poses and the base's tilt at each
// (core::map2d::planar, core::map2d::tilt), into `poses` and `tilt` (cleared first).
void slam_track(const core::Cloud& cloud, std::vector<core::map2d::Pose2>& poses,
                std::vector<Eigen::Vector2d>& tilt);

struct MapStep {
  std::uint64_t scan = 0;
  std::size_t points = 0, segments = 0;
  int matched = 0, added = 0, rejected = 0;
  // Wall time of the two stages (steady_clock); extract_ms includes making the virtual scan when
  // the step started from a cloud (add_cloud).
  double extract_ms = 0.0, slam_ms = 0.0;
};

class MapBuilder {
 public:
  explicit MapBuilder(MapBuilderOptions options);

  // A finished 3D scan: its virtual scan, then add_scan() with its pose track as the odometry.
  MapStep add_cloud(const core::Cloud& cloud);
  // A 2D scan taken at scan.odometry, after the odometry poses `odometry` (time order, since the
  // previous scan; the scan's own pose may be the last of them or not among them). `tilt`: empty
  // (unknown) or the base's tilt at each of those poses (core::map2d::tilt), the last also the
  // scan's.
  MapStep add_scan(const core::map2d::Scan2& scan, std::span<const core::map2d::Pose2> odometry,
                   std::span<const Eigen::Vector2d> tilt = {});

  const core::map2d::LineMap& map() const { return slam_.map(); }  // every feature in the filter
  // The map to write and score: confirmed features only (core::map2d::confirmed_features).
  core::map2d::LineMap published() const {
    return core::map2d::confirmed_features(slam_.map(), options_.min_observations);
  }
  std::size_t tentative() const;  // features in the filter not (yet) confirmed
  std::size_t objects() const {   // confirmed but not published: objects standing free
    return core::map2d::object_features(slam_.map(), options_.min_observations);
  }
  const std::vector<core::map2d::Scan2>& scans() const { return scans_; }
  const MapBuilderOptions& options() const { return options_; }
  std::uint64_t scans_added() const { return added_; }
  double max_step_ms() const { return max_step_ms_; }  // the longest extract_ms + slam_ms

 private:
  MapBuilderOptions options_;
  core::map2d::LineSlam slam_;
  core::map2d::Scan2 scratch_;
  std::vector<core::map2d::Pose2> track_;
  std::vector<Eigen::Vector2d> tilt_;
  std::vector<core::map2d::Scan2> scans_;
  std::uint64_t added_ = 0;
  double max_step_ms_ = 0.0;
};

}  // namespace yawscan::daemon
