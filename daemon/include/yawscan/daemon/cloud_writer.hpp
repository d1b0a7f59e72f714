// The cloud writer: a normal-priority thread that takes finished scans from the cloud pool,
// writes each in the configured formats to clouds.out_dir (atomically: temp file + rename;
// docs/formats.md), prunes to the newest clouds.keep scans, keeps a copy of it (the latest
// finished scan, for the `save` control command) and gives the cloud back. Never waits on the
// assembler; a slow disk only delays the return of clouds (the assembler then counts
// no_cloud_points).
#pragma once

#include <atomic>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "yawscan/config/sections.hpp"
#include "yawscan/core/formats/cloud_format.hpp"
#include "yawscan/daemon/cloud_pool.hpp"

namespace yawscan::daemon {

std::vector<core::formats::CloudFormat> cloud_formats(const config::CloudsConfig& clouds);

// Writes one cloud in every format to DIR/scanNNN.* (the 3DTK name, for all formats alike);
// returns the paths, or the first error.
core::Expected<std::vector<std::string>> write_cloud_files(
    const core::Cloud& cloud, const std::vector<core::formats::CloudFormat>& formats,
    const std::string& dir);

class CloudWriter {
 public:
  CloudWriter(const config::CloudsConfig& config, CloudPool& pool);
  ~CloudWriter();

  // Called on the writer's thread with every finished scan before it goes back to the pool (the
  // 2D mapper takes its virtual scan here). Set before start(); it must not keep the reference.
  using Observer = std::function<void(const core::Cloud&)>;
  void set_observer(Observer observer) { observer_ = std::move(observer); }

  void start();
  void stop();  // writes what is queued first
  // Writes everything queued now, on the caller's thread (replay, and stop()).
  void drain();

  nlohmann::json status() const;

  // The latest finished scan (its copy, taken on the writer's thread) written in `formats` to
  // `dir` as write_cloud_files() does; kNotFound when no scan has finished since start. Any
  // thread; the writer waits meanwhile, never the assembler.
  struct Saved {
    std::vector<std::string> files;
    std::uint64_t index = 0;
    std::size_t points = 0;
  };
  core::Expected<Saved> save_latest(const std::string& dir,
                                    const std::vector<core::formats::CloudFormat>& formats);

 private:
  void run();
  void write(core::Cloud* cloud);

  config::CloudsConfig config_;
  std::vector<core::formats::CloudFormat> formats_;
  CloudPool& pool_;
  Observer observer_;
  std::atomic<bool> running_{false};
  std::thread thread_;
  std::mutex write_mutex_;  // one writer at a time (the thread, or drain() on stop)
  std::deque<std::vector<std::string>> kept_;  // files of the newest scans (clouds.keep)
  mutable std::mutex status_mutex_;
  std::string last_error_;
  std::vector<std::string> last_files_;
  std::atomic<std::uint64_t> written_{0}, failed_{0}, points_{0}, removed_{0};
  std::atomic<double> last_write_s_{0.0};
  // The latest finished cloud, reserved at construction (clouds.max_points, max_lines): copying
  // into it never allocates.
  std::mutex latest_mutex_;
  core::Cloud latest_;
  bool has_latest_ = false;
};

}  // namespace yawscan::daemon
