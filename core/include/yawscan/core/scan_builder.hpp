// Scan boundaries by drive angle (paper 001 §II-A): a yawing scan is one full turn of the drive
// (360 deg), a yawing scan top half a turn (180 deg). Scan k holds the points whose unwrapped,
// calibrated drive angle (at the line's middle) lies in [k, k + 1) turns, so every scan starts at
// drive angle 0 (or 180 for the second half-turn of a yawing scan top). Points arrive line by line
// from the move compensation (a line wholly in one scan); at a boundary the full cloud goes to the
// sink and the next one is taken from it. The scan the builder starts in is partial: skipped unless
// keep_partial; so is one the drive leaves back the way it came in (it reversed). No allocation.
#pragma once

#include <cstdint>
#include <span>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/scanner_geometry.hpp"

namespace yawscan::core {

// Where clouds come from and go to (the daemon's pool and mapper ring; a vector in tests).
class CloudSink {
 public:
  virtual ~CloudSink() = default;
  virtual Cloud* acquire() = 0;  // an empty cloud with its capacity reserved; null: none free
  virtual void finish(Cloud* cloud) = 0;   // a complete scan
  virtual void discard(Cloud* cloud) = 0;  // a partial scan, given back
};

struct ScanBuilderConfig {
  ScannerMount mount;
  bool keep_partial = false;  // hand on the partial first (and last) scan instead of dropping it
};

struct ScanBuilderStats {
  std::uint64_t scans = 0;            // finished
  std::uint64_t partial = 0;          // dropped (or handed on) as partial
  std::uint64_t points = 0;           // into clouds
  std::uint64_t no_cloud_points = 0;  // dropped because the sink had no free cloud
  std::uint64_t full_points = 0;      // dropped because a cloud was full
};

class ScanBuilder {
 public:
  explicit ScanBuilder(ScanBuilderConfig config);

  // One line's points. A line belongs to one scan as a whole, the one its middle's unwrapped
  // drive angle `line_drive_rad` falls in (its beams span a degree or so of the turn; interlaced
  // lines mix revolutions, so beam by beam would flip across the boundary). `line_pose`: the
  // base at the line's middle (the cloud's track); `first_pose`: at its first beam (a new
  // cloud's origin).
  void add_line(std::span<const CloudPoint> points, double line_drive_rad,
                const StampedPose& line_pose, const StampedPose& first_pose, CloudSink& sink);
  // Hands on (keep_partial) or gives back the scan in progress: at stop or after a long gap.
  void flush(CloudSink& sink);

  const ScanBuilderStats& stats() const { return stats_; }
  std::int64_t scan_of(double drive_unwrapped_rad) const;

 private:
  void begin(std::int64_t k, const StampedPose& origin, CloudSink& sink);

  ScanBuilderConfig config_;
  double turn_rad_;
  bool started_ = false;
  bool partial_ = true;  // the scan in progress began mid-turn
  std::int64_t scan_ = 0;
  std::int64_t direction_ = 0;  // +1 / -1: the way the drive entered the scan in progress
  std::uint64_t next_index_ = 0;
  Cloud* current_ = nullptr;
  ScanBuilderStats stats_;
};

}  // namespace yawscan::core
