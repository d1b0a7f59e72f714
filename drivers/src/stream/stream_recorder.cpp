// StreamRecorder (see header).
#include "yawscan/drivers/stream/stream_recorder.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "yawscan/core/scanner_geometry.hpp"

namespace yawscan::drivers::stream {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

core::StampedPose stamped(const ScanMarker& m) {
  core::StampedPose p;
  p.time = core::mono_from_ns(m.time_ns);
  const Eigen::Quaterniond q(m.pose.qw, m.pose.qx, m.pose.qy, m.pose.qz);
  const double n = q.norm();
  if (std::isfinite(n) && n > 1e-9) p.rotation = q.normalized();
  p.translation = {m.pose.tx, m.pose.ty, m.pose.tz};
  return p;
}

}  // namespace

StreamRecorder::StreamRecorder(RecorderConfig config)
    : config_(std::move(config)), geometry_(config_.description.mount) {
  geometry_.range_bias_m = 0.0;
}

core::Cloud StreamRecorder::new_cloud(std::uint32_t scan, const ScanMarker* start) const {
  core::Cloud c;
  c.index = scan;
  c.mount = config_.description.mount;
  c.pattern = c.mount.pattern;
  if (start != nullptr) {
    c.origin = stamped(*start);
    if (config_.frame == Frame::kSensor) {  // the points are in the drive frame, not the world
      c.origin.rotation = Eigen::Quaterniond::Identity();
      c.origin.translation = Eigen::Vector3d::Zero();
    }
  }
  return c;
}

void StreamRecorder::sequence(std::uint64_t seq) {
  if (expected_seq_ && seq != *expected_seq_) gap_in_scan_ = true;
  expected_seq_ = seq + 1;
}

void StreamRecorder::add(const Decoded& m) {
  if (const auto* p = std::get_if<Points>(&m.message)) {
    sequence(p->header.seq);
    add_points(*p);
  } else if (const auto* s = std::get_if<ScanMarker>(&m.message)) {
    sequence(s->seq);
    if (m.type == MsgType::kScanStart) {
      scan_start(*s);
    } else {
      scan_end(*s);
    }
  } else if (const auto* g = std::get_if<Gap>(&m.message)) {
    gap_in_scan_ = true;
    expected_seq_ = g->first_seq + g->missed;
  }
}

void StreamRecorder::abandon_open_scan() {
  ++counts_.incomplete_scans;
  if (config_.split) {  // its points are not kept after all
    counts_.points -= current_.size();
    counts_.skipped_points += current_.size();
    current_ = core::Cloud{};
  }
  open_scan_.reset();
}

void StreamRecorder::scan_start(const ScanMarker& m) {
  if (done()) return;
  if (open_scan_) abandon_open_scan();  // its end was lost
  open_scan_ = m.scan;
  recording_ = true;
  gap_in_scan_ = false;
  if (config_.split) {
    current_ = new_cloud(m.scan, &m);
  } else if (!all_started_) {
    all_ = new_cloud(m.scan, &m);
    all_started_ = all_has_origin_ = true;
  } else if (!all_has_origin_) {  // points came first: the origin from the first scan start
    all_.origin = new_cloud(m.scan, &m).origin;
    all_has_origin_ = true;
  }
}

void StreamRecorder::scan_end(const ScanMarker& m) {
  if (done() || !open_scan_ || *open_scan_ != m.scan) return;  // its start came before ours
  open_scan_.reset();
  ++counts_.complete_scans;
  if (gap_in_scan_) ++counts_.scans_with_gaps;
  if (config_.split) completed_.push_back(std::move(current_));
  current_ = core::Cloud{};
}

void StreamRecorder::add_points(const Points& p) {
  core::Cloud* into = nullptr;
  if (p.header.frame == config_.frame && !done()) {
    if (config_.split) {
      if (open_scan_ && *open_scan_ == p.header.scan) into = &current_;
    } else if (config_.scans == 0 || recording_) {
      if (!all_started_) {
        all_ = new_cloud(p.header.scan, nullptr);
        all_.origin.time = core::mono_from_ns(p.header.base_time_ns);
        all_started_ = true;
      }
      into = &all_;
    }
  }
  if (into == nullptr) {
    counts_.skipped_points += p.count();
    return;
  }
  const bool sensor = config_.frame == Frame::kSensor;
  for (std::size_t i = 0; i < p.count(); ++i) {
    const WirePoint w = p.point(i);
    core::CloudPoint c;
    c.time = core::mono_from_ns(p.header.base_time_ns + static_cast<std::int64_t>(w.dt_ns));
    c.line = p.header.line;
    c.intensity = w.intensity;
    if (sensor) {
      c.range_m = w.a;
      c.theta_rad = w.b;
      c.phi_rad = w.c;
      c.sensor = core::point_in_drive(geometry_, static_cast<double>(w.b), static_cast<double>(w.c),
                                      static_cast<double>(w.a))
                     .cast<float>();
      c.world = c.sensor;
      c.beam = beam_index(config_.description, static_cast<double>(w.c));
    } else {
      c.world = {w.a, w.b, w.c};
      c.sensor = {kNaN, kNaN, kNaN};
      c.range_m = c.theta_rad = c.phi_rad = kNaN;
    }
    into->push(c);
  }
  counts_.points += p.count();
}

std::vector<core::Cloud> StreamRecorder::finish() {
  if (open_scan_) abandon_open_scan();
  if (config_.split) return std::exchange(completed_, {});
  std::vector<core::Cloud> out;
  out.push_back(std::move(all_));
  all_ = core::Cloud{};
  all_started_ = all_has_origin_ = false;
  return out;
}

}  // namespace yawscan::drivers::stream
