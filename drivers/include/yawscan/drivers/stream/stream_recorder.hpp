// Accumulates a point stream into clouds (yawscanctl record): one cloud of every point, or one
// per completed scan (scan start ... scan end; for 3DTK's scanNNN files). Frames (docs/cli.md
// "yawscanctl record"): sensor points keep (r, theta, phi, i) as range/theta/phi/intensity and
// get x,y,z = sx,sy,sz = the point in the drive frame (core::point_in_drive, the hello's mount),
// origin identity; world points are x,y,z with range, theta, phi and sx,sy,sz NaN, origin the
// (first) scan start's pose. Time = block base + dt; line = the LMS line's number. Pure.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "yawscan/core/cloud.hpp"
#include "yawscan/drivers/stream/stream_description.hpp"
#include "yawscan/drivers/stream/stream_messages.hpp"

namespace yawscan::drivers::stream {

struct RecorderConfig {
  Frame frame = Frame::kSensor;   // blocks in another frame are skipped
  StreamDescription description;  // the mount, the pattern, the fan (beam numbers)
  std::uint64_t scans = 0;        // > 0: from the first scan start, until this many are complete
  bool split = false;             // one cloud per completed scan instead of one for everything
};

struct RecorderCounts {
  std::uint64_t points = 0;            // kept
  std::uint64_t skipped_points = 0;    // before the first scan start (scans > 0), outside a
                                       // complete scan (split), after the last scan, other frame
  std::uint64_t complete_scans = 0;    // their start and end seen (counted even with gaps)
  std::uint64_t incomplete_scans = 0;  // started, but the end never came (lost, or stopped)
  std::uint64_t scans_with_gaps = 0;   // complete scans during which data was lost
};

class StreamRecorder {
 public:
  explicit StreamRecorder(RecorderConfig config);

  // Points, scan markers and gaps; other messages are ignored.
  void add(const Decoded& m);
  // The requested number of scans is complete (never with scans = 0).
  bool done() const { return config_.scans > 0 && counts_.complete_scans >= config_.scans; }
  const RecorderCounts& counts() const { return counts_; }

  // Ends the recording: with split, the completed scans in order (a scan still open counts as
  // incomplete); else one cloud with every point kept (index: the first scan seen).
  std::vector<core::Cloud> finish();

 private:
  void add_points(const Points& p);
  void scan_start(const ScanMarker& m);
  void scan_end(const ScanMarker& m);
  void abandon_open_scan();
  void sequence(std::uint64_t seq);
  core::Cloud new_cloud(std::uint32_t scan, const ScanMarker* start) const;

  RecorderConfig config_;
  core::ScannerMount geometry_;  // the mount without the range bias: r is corrected already
  RecorderCounts counts_;
  core::Cloud all_;              // without split
  bool all_started_ = false;     // its index is set
  bool all_has_origin_ = false;  // its origin is a scan start's
  core::Cloud current_;          // with split: the open scan
  std::vector<core::Cloud> completed_;
  std::optional<std::uint32_t> open_scan_;  // a scan start seen, its end not yet
  bool recording_ = false;                  // scans > 0: the first scan start came
  bool gap_in_scan_ = false;
  std::optional<std::uint64_t> expected_seq_;
};

}  // namespace yawscan::drivers::stream
