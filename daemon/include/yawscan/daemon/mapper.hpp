// The mapper: a normal-priority thread that builds the 2D line map while the robot drives
// (map2d.enabled; docs/map2d.md). The cloud writer hands it every finished scan (take(), on the
// writer's thread: the virtual scan is made there, so the cloud goes back to the pool at once);
// the thread runs the line extraction and the EKF SLAM on each, and rewrites map.json, map.svg and
// map.png in map2d.out_dir every map2d.write_period_s while the map grows and once more at stop()
// (atomically). It outlives the pipeline: a config reload keeps the map.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "yawscan/config/sections.hpp"
#include "yawscan/core/error.hpp"
#include "yawscan/daemon/map_builder.hpp"

namespace yawscan::daemon {

class Mapper {
 public:
  explicit Mapper(const config::YawscanConfig& config);
  ~Mapper();

  void start();
  void stop();  // integrates what is queued, writes the files a last time

  // Any thread (the cloud writer's): the scan's virtual scan and pose track, queued for the
  // thread; a full queue (map2d.queue) drops its oldest (counted).
  void take(const core::Cloud& cloud);

  // Writes the map files now (the `map2d save` path and stop()); kInvalidArgument without an
  // out_dir; returns the paths.
  core::Expected<std::vector<std::string>> write_files();

  nlohmann::json status() const;

 private:
  struct Item {
    core::map2d::Scan2 scan;
    std::vector<core::map2d::Pose2> track;
    std::vector<Eigen::Vector2d> tilt;  // the base's at each track pose
  };
  void run();
  void process(Item& item);

  config::Map2dConfig config_;
  std::string source_;
  MapBuilder builder_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  mutable std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Item> queue_;
  std::uint64_t dropped_ = 0;
  mutable std::mutex map_mutex_;  // builder_ and the counters below (status() reads them)
  MapStep last_step_;
  std::uint64_t writes_ = 0, write_failures_ = 0;
  std::string last_error_;
  std::vector<std::string> last_files_;
  bool dirty_ = false;
  std::chrono::steady_clock::time_point last_write_{};
  core::map2d::VirtualScanConfig virtual_scan_;
};

}  // namespace yawscan::daemon
