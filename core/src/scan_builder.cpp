// ScanBuilder (see header).
#include "yawscan/core/scan_builder.hpp"

#include <cmath>

namespace yawscan::core {

ScanBuilder::ScanBuilder(ScanBuilderConfig config)
    : config_(config), turn_rad_(turn_per_scan_rad(config.mount.pattern)) {}

std::int64_t ScanBuilder::scan_of(double drive_unwrapped_rad) const {
  return static_cast<std::int64_t>(std::floor(drive_unwrapped_rad / turn_rad_));
}

void ScanBuilder::add_line(std::span<const CloudPoint> points, double line_drive_rad,
                           const StampedPose& line_pose, const StampedPose& first_pose,
                           CloudSink& sink) {
  if (points.empty()) return;
  const std::int64_t k = scan_of(line_drive_rad);
  if (!started_ || k != scan_) begin(k, first_pose, sink);
  if (current_ == nullptr) {
    // Not a skipped partial scan: the sink had no cloud for it.
    if (!partial_ || config_.keep_partial) stats_.no_cloud_points += points.size();
    return;
  }
  if (!current_->push_track(line_pose)) {  // more lines than clouds.max_lines: the cloud is full
    stats_.full_points += points.size();
    current_->dropped += points.size();
    return;
  }
  const auto line = static_cast<std::uint32_t>(current_->track.size() - 1);
  for (const CloudPoint& point : points) {
    CloudPoint p = point;
    p.line = line;
    if (current_->push(p)) {
      ++stats_.points;
    } else {
      ++stats_.full_points;
    }
  }
}

void ScanBuilder::begin(std::int64_t k, const StampedPose& origin, CloudSink& sink) {
  // Crossing into the neighbouring scan is a boundary: the next one begins at one, and the scan
  // in progress is complete if it began at one too and the drive left it on the far side (not
  // back where it came in: the drive reversed). Any other jump (a gap of more than a scan) leaves
  // both partial.
  const std::int64_t step = started_ ? k - scan_ : 0;
  const bool boundary = step == 1 || step == -1;
  if (current_ != nullptr) {
    if (boundary && !partial_ && step == direction_) {
      ++stats_.scans;
      sink.finish(current_);
    } else {
      ++stats_.partial;
      config_.keep_partial ? sink.finish(current_) : sink.discard(current_);
    }
    current_ = nullptr;
  }
  started_ = true;
  partial_ = !boundary;
  direction_ = boundary ? step : 0;
  scan_ = k;
  if (partial_ && !config_.keep_partial) {
    ++stats_.partial;  // skipped to the next boundary
    return;
  }
  current_ = sink.acquire();
  if (current_ == nullptr) return;
  current_->index = next_index_++;
  current_->pattern = config_.mount.pattern;
  current_->mount = config_.mount;
  current_->origin = origin;
}

void ScanBuilder::flush(CloudSink& sink) {
  if (current_ != nullptr) {
    ++stats_.partial;
    config_.keep_partial ? sink.finish(current_) : sink.discard(current_);
    current_ = nullptr;
  }
  started_ = false;
  partial_ = true;
}

}  // namespace yawscan::core
