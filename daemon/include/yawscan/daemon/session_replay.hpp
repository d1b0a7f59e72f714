// Offline replay of a recorded session (`yawscanctl replay`): the recording's configuration, its
// inputs pushed into the assembler's rings step by step exactly as they were consumed, the same
// Assembler, and the clouds written as the daemon writes them — identical files, as fast as the
// machine goes.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "yawscan/config/sections.hpp"
#include "yawscan/core/cloud.hpp"
#include "yawscan/core/error.hpp"
#include "yawscan/core/formats/cloud_format.hpp"

namespace yawscan::daemon {

struct ReplayOptions {
  std::string out_dir;  // where scanNNN.* go; empty: the recording's clouds.out_dir
  std::vector<core::formats::CloudFormat> formats;  // empty: the recording's clouds.formats
  // `key.path=value` changes to the recording's configuration (a calibration to try, say).
  std::vector<std::string> assignments;
  // Serve the replayed points as the daemon does, on a stream server bound to "HOST:PORT" (port
  // 0: any free one); empty: no stream. The replay waits while the server's ring is over half
  // full, so nothing is dropped on the way in. With a stream, a recording without
  // clouds.out_dir and no out_dir writes no clouds.
  std::string serve;
  int wait_clients = 0;  // start only once this many clients subscribed
  std::chrono::seconds wait_timeout{60};
  std::function<void(const std::string& endpoint)> on_listening;  // e.g. print `stream: ...`
  double speed = 0.0;        // 0: as fast as the machine goes; 1: real time; 10: ten times faster
  int repeat = 1;            // replay the session this many times (a fresh assembler each time)
  bool write_clouds = true;  // false: no cloud files, whatever the recording's clouds.out_dir
  // The recording's configuration (with `assignments` applied), once before the first record.
  std::function<void(const config::YawscanConfig&)> on_config;
  // Every finished scan, as the daemon's cloud writer hands it to the 2D mapper.
  std::function<void(const core::Cloud&)> on_cloud;
};

struct ReplayResult {
  std::uint64_t records = 0, steps = 0, lines = 0, points = 0, scans = 0;
  std::uint64_t lost = 0;  // records the recorder had to drop: the clouds may differ
  double session_s = 0.0;  // from the first to the last step
  double replay_s = 0.0;   // wall time of the replay
  std::vector<std::string> files;
  std::string out_dir;
  std::string stream;  // the endpoint served, if any
  std::uint64_t streamed_points = 0, stream_dropped_blocks = 0;
};

// `path`: a session directory or its session.yss.
core::Expected<ReplayResult> replay_session(const std::string& path, const ReplayOptions& options);

}  // namespace yawscan::daemon
