// Offline replay of a recorded session (`yawscanctl replay`): the recording's configuration, its
// inputs pushed into the assembler's rings step by step exactly as they were consumed, the same
// Assembler, and the clouds written as the daemon writes them — identical files, as fast as the
// machine goes.
#pragma once

#include <string>
#include <vector>

#include "yawscan/core/error.hpp"
#include "yawscan/core/formats/cloud_format.hpp"

namespace yawscan::daemon {

struct ReplayOptions {
  std::string out_dir;  // where scanNNN.* go; empty: the recording's clouds.out_dir
  std::vector<core::formats::CloudFormat> formats;  // empty: the recording's clouds.formats
  // `key.path=value` changes to the recording's configuration (a calibration to try, say).
  std::vector<std::string> assignments;
};

struct ReplayResult {
  std::uint64_t records = 0, steps = 0, lines = 0, points = 0, scans = 0;
  std::uint64_t lost = 0;  // records the recorder had to drop: the clouds may differ
  double session_s = 0.0;  // from the first to the last step
  double replay_s = 0.0;   // wall time of the replay
  std::vector<std::string> files;
  std::string out_dir;
};

// `path`: a session directory or its session.yss.
core::Expected<ReplayResult> replay_session(const std::string& path, const ReplayOptions& options);

}  // namespace yawscan::daemon
