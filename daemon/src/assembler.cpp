// Assembler (see header).
#include "yawscan/daemon/assembler.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "yawscan/daemon/scanner_setup.hpp"

namespace yawscan::daemon {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

template <class T>
void store_max(std::atomic<T>& a, T v) {
  if (v > a.load(std::memory_order_relaxed)) a.store(v, std::memory_order_relaxed);
}
void bump(std::atomic<std::uint64_t>& a, std::uint64_t n = 1) {
  a.fetch_add(n, std::memory_order_relaxed);
}

// The largest reflectivity level of a measuring mode (0: it has none).
float reflectivity_max(drivers::lms::MeasuringMode mode) {
  using M = drivers::lms::MeasuringMode;
  switch (mode) {
    case M::k8mReflectivity8:
      return 7.0f;
    case M::k16mReflectivity4:
      return 3.0f;
    case M::k32mReflector:
      return 1.0f;
    case M::kReflectivityOnly:
      return 255.0f;
    default:
      return 0.0f;
  }
}

}  // namespace

AssemblerInputs inputs_of(LmsLink* lms, CanLink* can, GpioLink* gpio) {
  AssemblerInputs in;
  if (lms != nullptr) in.lines = &lms->ring();
  if (can != nullptr) {
    in.drive = &can->drive_ring();
    in.wheels = &can->wheel_ring();
    in.gyro = &can->gyro_ring();
    in.incline = &can->incline_ring();
    in.sonar = &can->sonar_ring();
  }
  if (gpio != nullptr) in.index = &gpio->ring();
  return in;
}

Assembler::Assembler(const config::YawscanConfig& config, AssemblerInputs in, AssemblerOutputs out)
    : in_(in),
      out_(out),
      line_wait_(std::chrono::milliseconds(config.scanner.line_wait_ms)),
      drive_(config.scan_drive),
      odometry_(dead_reckoning_config(config.base)),
      poses_(pose_buffer_config(config.scanner)),
      compensator_(move_compensation_config(config.scanner)),
      builder_(scan_builder_config(config)),
      shadow_{config.scanner.shadow_filter_deg * std::numbers::pi / 180.0, 1} {
  for (auto& s : stats_.sonar_m) s.store(std::numeric_limits<float>::quiet_NaN());
  publish_odometry();
}

std::size_t Assembler::take_base_samples() {
  std::size_t popped = 0;
  // Gyro first, up to the newest wheel sample's time, then the wheels: heading is interpolated
  // from gyro data that brackets each wheel sample as far as it has arrived.
  GyroSample g;
  while (in_.gyro != nullptr && in_.gyro->try_pop(g)) {
    if (out_.tap != nullptr) out_.tap->gyro(g);
    odometry_.add_gyro(g.received, g.yaw_rate_rad_s, g.valid);
    bump(stats_.gyro_samples);
    ++popped;
  }
  InclineSample i;
  while (in_.incline != nullptr && in_.incline->try_pop(i)) {
    if (out_.tap != nullptr) out_.tap->incline(i);
    odometry_.add_incline(i.received, i.pitch_rad, i.roll_rad, i.valid);
    bump(stats_.incline_samples);
    ++popped;
  }
  WheelSample w;
  bool moved = false;
  while (in_.wheels != nullptr && in_.wheels->try_pop(w)) {
    if (out_.tap != nullptr) out_.tap->wheels(w);
    odometry_.add_wheels(w.received, w.left_m, w.right_m);
    poses_.add(odometry_.pose3());
    bump(stats_.wheel_samples);
    moved = true;
    ++popped;
  }
  if (moved) publish_odometry();
  SonarSample s;
  while (in_.sonar != nullptr && in_.sonar->try_pop(s)) {  // status only: not recorded
    bump(stats_.sonar_samples);
    for (std::size_t k = 0; k < s.range_m.size(); ++k) {
      const std::size_t index = s.first + k;
      if (index >= stats_.sonar_m.size()) break;
      stats_.sonar_m[index].store(s.range_m[k], std::memory_order_relaxed);
      if (index + 1 > stats_.sonars.load(std::memory_order_relaxed) && !std::isnan(s.range_m[k])) {
        stats_.sonars.store(index + 1, std::memory_order_relaxed);
      }
    }
  }
  return popped;
}

void Assembler::publish_odometry() {
  const core::Pose2& p = odometry_.pose();
  stats_.x_m.store(p.x_m, std::memory_order_relaxed);
  stats_.y_m.store(p.y_m, std::memory_order_relaxed);
  stats_.z_m.store(odometry_.z_m(), std::memory_order_relaxed);
  stats_.yaw_rad.store(p.yaw_rad, std::memory_order_relaxed);
  stats_.pitch_rad.store(odometry_.pitch_rad(), std::memory_order_relaxed);
  stats_.roll_rad.store(odometry_.roll_rad(), std::memory_order_relaxed);
  stats_.distance_m.store(odometry_.distance_m(), std::memory_order_relaxed);
  stats_.bias.store(odometry_.gyro_bias(), std::memory_order_relaxed);
  stats_.pose_time_ns.store(core::to_ns(odometry_.time()), std::memory_order_relaxed);
}

bool Assembler::ready(const LmsLine& line, core::MonoTime now) const {
  if (now - line.received >= line_wait_) return true;  // waited long enough: decide now
  const core::MonoTime end = line.timing.sweep_end;
  const auto& history = drive_.history();
  const bool drive_covers = !history.empty() && history.newest().time >= end;
  const bool pose_covers = !poses_.empty() && poses_.newest() >= end;
  return drive_covers && pose_covers;
}

void Assembler::step(core::MonoTime now, RtLog& log, core::MonoTime (*clock)()) {
  std::size_t popped = drive_.step(now, in_.drive, in_.index, log, out_.tap);
  popped += take_base_samples();
  LmsLine* slot = nullptr;
  while (in_.lines != nullptr) {
    if (pending_count_ == kMaxPending) {  // should not happen: lines wait 40 ms at 75 Hz
      bump(stats_.lines_overflow);
      process(pending_[0], log, clock);
      for (std::size_t i = 1; i < pending_count_; ++i) pending_[i - 1] = pending_[i];
      --pending_count_;
    }
    slot = &pending_[pending_count_];
    if (!in_.lines->try_pop(*slot)) break;
    if (paused_.load(std::memory_order_relaxed)) {  // scanning stopped: the line is not used
      bump(stats_.lines_paused);
      continue;
    }
    if (out_.tap != nullptr) out_.tap->line(*slot);
    ++pending_count_;
    ++popped;
  }
  const bool waiting = pending_count_ > 0;
  std::size_t done = 0;
  while (done < pending_count_ && ready(pending_[done], now)) process(pending_[done++], log, clock);
  if (done > 0) {
    for (std::size_t i = done; i < pending_count_; ++i) pending_[i - done] = pending_[i];
    pending_count_ -= done;
  }
  stats_.lines_waiting.store(pending_count_, std::memory_order_relaxed);
  if (out_.tap != nullptr && (popped > 0 || waiting)) out_.tap->step(now);
  if (now - latency_published_ >= std::chrono::seconds(1)) {
    const core::LatencySummary l = latency_.summary();
    stats_.latency_p50_ns.store(l.p50.count(), std::memory_order_relaxed);
    stats_.latency_p99_ns.store(l.p99.count(), std::memory_order_relaxed);
    stats_.latency_max_ns.store(l.max.count(), std::memory_order_relaxed);
    stats_.latency_count.store(l.count, std::memory_order_relaxed);
    latency_published_ = now;
  }
}

void Assembler::process(const LmsLine& line, RtLog& log, core::MonoTime (*clock)()) {
  bump(stats_.lines);
  const std::size_t n = std::min<std::size_t>(line.count.values, drivers::lms::kMaxValues);
  const double unit =
      drivers::lms::unit_metres(line.count.units.value_or(drivers::lms::Units::kMm));
  const float refl_max = reflectivity_max(line.mode);
  for (std::size_t i = 0; i < n; ++i) {
    const drivers::lms::Value v = drivers::lms::decode_value(line.raw[i], line.mode);
    ranges_[i] =
        v.valid() ? static_cast<float>(v.distance * unit) : std::numeric_limits<float>::quiet_NaN();
    intensities_[i] = refl_max > 0 ? static_cast<float>(v.reflectivity) / refl_max : 0.0f;
    times_[i] = line.timing.beam_time(i);
  }
  if (in_.wheels == nullptr) {
    // No base on the bus: the robot stands at its configured start pose.
    core::StampedPose still = odometry_.pose3();
    if (poses_.empty()) {
      still.time = line.timing.sweep_end - std::chrono::seconds(1);
      poses_.add(still);
    }
    still.time = line.timing.sweep_end;
    poses_.add(still);
  }
  constexpr double kRad = std::numbers::pi / 180.0;
  const std::size_t shadowed = core::filter_shadows(
      {ranges_.data(), n}, line.timing.step_deg * kRad, shadow_, shadow_scratch_);
  if (shadowed > 0) bump(stats_.beams_shadowed, shadowed);
  const core::LineBeams beams{{ranges_.data(), n},
                              {intensities_.data(), n},
                              {times_.data(), n},
                              line.timing.start_deg * kRad,
                              line.timing.step_deg * kRad};
  const core::LineResult r = compensator_.project(beams, drive_.history(), poses_, points_);
  bump(stats_.beams_out_of_range, r.out_of_range);
  store_max(stats_.max_pose_gap_ns, r.pose_gap.count());
  if (r.pose_status == core::PoseLookup::kExtrapolated) bump(stats_.lines_extrapolated);
  switch (r.status) {
    case core::LineStatus::kEmpty:
      bump(stats_.lines_empty);
      return;
    case core::LineStatus::kNoDrive:
      bump(stats_.lines_no_drive);
      log.log(line.received, config::LogLevel::kDebug, "LMS line {}: no drive angle, dropped",
              line.seq);
      return;
    case core::LineStatus::kNoPose:
      bump(stats_.lines_no_pose);
      log.log(line.received, config::LogLevel::kDebug,
              "LMS line {}: no odometry within {:.1f} ms, dropped", line.seq,
              static_cast<double>(r.pose_gap.count()) / 1e6);
      return;
    case core::LineStatus::kOk:
      break;
  }
  bump(stats_.lines_used);
  bump(stats_.points, r.points);
  const std::span<const core::CloudPoint> points(points_.data(), r.points);
  if (out_.clouds != nullptr) {
    builder_.add_line(points, r.drive_mid_rad, r.mid_pose, r.first_pose, *out_.clouds);
    const core::ScanBuilderStats& b = builder_.stats();
    stats_.scans.store(b.scans, std::memory_order_relaxed);
    stats_.partial_scans.store(b.partial, std::memory_order_relaxed);
    stats_.no_cloud_points.store(b.no_cloud_points, std::memory_order_relaxed);
    stats_.full_points.store(b.full_points, std::memory_order_relaxed);
  }
  stats_.drive_deg.store(r.drive_mid_rad * kDeg, std::memory_order_relaxed);
  if (out_.stream != nullptr) stream_line(line, r, points);
  if (clock != nullptr) latency_.record(clock() - line.received);
}

void Assembler::finish(core::MonoTime now, RtLog& log) {
  for (std::size_t i = 0; i < pending_count_; ++i) process(pending_[i], log, nullptr);
  pending_count_ = 0;
  if (out_.tap != nullptr) out_.tap->step(now);
  if (out_.clouds != nullptr) builder_.flush(*out_.clouds);
  stream_scan_ = -1;  // the scan in progress is not whole: it gets no scan end on the stream
}

StreamMarker marker_at(const core::StampedPose& pose, std::uint32_t scan) {
  StreamMarker m;
  m.time_ns = core::to_ns(pose.time);
  m.scan = scan;
  m.qw = static_cast<float>(pose.rotation.w());
  m.qx = static_cast<float>(pose.rotation.x());
  m.qy = static_cast<float>(pose.rotation.y());
  m.qz = static_cast<float>(pose.rotation.z());
  m.tx = static_cast<float>(pose.translation.x());
  m.ty = static_cast<float>(pose.translation.y());
  m.tz = static_cast<float>(pose.translation.z());
  return m;
}

void Assembler::push_marker(StreamItem::Kind kind, const StreamMarker& m) {
  if (!out_.stream->try_push(StreamItem::of(kind, m))) bump(stats_.stream_dropped);
}

void Assembler::stream_line(const LmsLine& line, const core::LineResult& r,
                            std::span<const core::CloudPoint> points) {
  const std::int64_t scan = builder_.scan_of(r.drive_mid_rad);
  const auto scan32 = static_cast<std::uint32_t>(scan);
  if (scan != stream_scan_) {  // the drive crossed into another scan: end the last, start this
    // The scan the assembler starts in began before it: partial, it gets an end but no start.
    if (stream_scan_ >= 0) {
      push_marker(StreamItem::Kind::kScanEnd, stream_end_);
      push_marker(StreamItem::Kind::kScanStart, marker_at(r.first_pose, scan32));
    }
    stream_scan_ = scan;
    stream_end_ = StreamMarker{};
  }
  std::uint64_t dropped = 0;
  for (const core::CloudPoint& p : points) {
    const StreamPoint s{core::to_ns(p.time), p.range_m,   p.theta_rad, p.phi_rad, p.intensity,
                        p.world.x(),         p.world.y(), p.world.z(), p.beam};
    if (!out_.stream->try_push(StreamItem::of(s))) ++dropped;
  }
  if (dropped > 0) bump(stats_.stream_dropped, dropped);
  StreamMarker end = marker_at(r.mid_pose, scan32);
  end.time_ns = points.empty() ? end.time_ns : core::to_ns(points.back().time);
  end.received_ns = core::to_ns(line.received);
  end.line = static_cast<std::uint32_t>(line.seq);
  end.points = static_cast<std::uint32_t>(points.size());
  push_marker(StreamItem::Kind::kLineEnd, end);
  const std::uint32_t total = stream_end_.points + end.points;
  stream_end_ = marker_at(r.mid_pose, scan32);
  stream_end_.points = total;
  if (out_.stream_bell != nullptr) out_.stream_bell->ring();
}

nlohmann::json Assembler::status(core::MonoTime now) const {
  const std::int64_t t = stats_.pose_time_ns.load();
  nlohmann::json sonar = nlohmann::json::array();
  for (std::size_t k = 0; k < stats_.sonars.load(); ++k) {
    const float r = stats_.sonar_m[k].load();
    sonar.push_back(std::isnan(r) ? nlohmann::json(nullptr) : nlohmann::json(r));
  }
  const auto ms = [](std::int64_t ns) { return static_cast<double>(ns) / 1e6; };
  nlohmann::json clouds = nullptr;
  if (out_.clouds != nullptr) {
    const RingCounters f = out_.clouds->finished_counters();
    clouds = {{"pool", out_.clouds->size()},
              {"free", out_.clouds->free_approx()},
              {"finished", f.pushed},
              {"queued", f.size}};
  }
  return {
      {"drive", drive_.status(now)},
      {"odometry",
       {{"x_m", stats_.x_m.load()},
        {"y_m", stats_.y_m.load()},
        {"z_m", stats_.z_m.load()},
        {"yaw_deg", stats_.yaw_rad.load() * kDeg},
        {"pitch_deg", stats_.pitch_rad.load() * kDeg},
        {"roll_deg", stats_.roll_rad.load() * kDeg},
        {"distance_m", stats_.distance_m.load()},
        {"gyro_bias_deg_s", stats_.bias.load() * kDeg},
        {"wheel_samples", stats_.wheel_samples.load()},
        {"gyro_samples", stats_.gyro_samples.load()},
        {"incline_samples", stats_.incline_samples.load()},
        {"sonar_samples", stats_.sonar_samples.load()},
        {"sonar_m", sonar},
        {"age_s", t == 0 ? nlohmann::json(nullptr)
                         : nlohmann::json(core::to_seconds(now - core::mono_from_ns(t)))}}},
      {"scans",
       {{"lines", stats_.lines.load()},
        {"lines_used", stats_.lines_used.load()},
        {"lines_empty", stats_.lines_empty.load()},
        {"lines_no_drive", stats_.lines_no_drive.load()},
        {"lines_no_pose", stats_.lines_no_pose.load()},
        {"lines_extrapolated", stats_.lines_extrapolated.load()},
        {"lines_overflow", stats_.lines_overflow.load()},
        {"lines_waiting", stats_.lines_waiting.load()},
        {"max_pose_gap_ms", ms(stats_.max_pose_gap_ns.load())},
        {"points", stats_.points.load()},
        {"beams_out_of_range", stats_.beams_out_of_range.load()},
        {"beams_shadowed", stats_.beams_shadowed.load()},
        {"stream_dropped", stats_.stream_dropped.load()},
        {"paused", paused_.load()},
        {"lines_paused", stats_.lines_paused.load()},
        {"scans", stats_.scans.load()},
        {"partial_scans", stats_.partial_scans.load()},
        {"no_cloud_points", stats_.no_cloud_points.load()},
        {"full_points", stats_.full_points.load()},
        {"drive_deg", stats_.drive_deg.load()},
        {"clouds", clouds},
        {"latency_ms",
         {{"count", stats_.latency_count.load()},
          {"p50", ms(stats_.latency_p50_ns.load())},
          {"p99", ms(stats_.latency_p99_ns.load())},
          {"max", ms(stats_.latency_max_ns.load())}}}}},
  };
}

}  // namespace yawscan::daemon
