// The hard-timed assembler thread's work (paper 001 §II-A): it consumes the device rings —
// scanDrive samples and index edges into the DriveTracker (aligned drive angle, index check),
// wheel, gyro and inclinometer samples into 3D dead reckoning and its pose buffer, LMS lines into
// move compensation (every beam at its own time, drive angle and pose) — and hands the points to
// the stream ring and the finished scans (ScanBuilder, by drive angle) to the cloud pool's
// finished ring. A line waits (up to scanner.line_wait_ms) until the drive and the odometry cover
// it. step() never allocates, locks or blocks; the same object replays a recorded session.
#pragma once

#include <array>
#include <atomic>
#include <memory>

#include <nlohmann/json.hpp>

#include "yawscan/config/sections.hpp"
#include "yawscan/core/dead_reckoning.hpp"
#include "yawscan/core/latency_histogram.hpp"
#include "yawscan/core/move_compensation.hpp"
#include "yawscan/core/pose_buffer.hpp"
#include "yawscan/core/scan_builder.hpp"
#include "yawscan/core/shadow_filter.hpp"
#include "yawscan/daemon/can_link.hpp"
#include "yawscan/daemon/cloud_pool.hpp"
#include "yawscan/daemon/drive_tracker.hpp"
#include "yawscan/daemon/gpio_link.hpp"
#include "yawscan/daemon/lms_link.hpp"
#include "yawscan/daemon/rt/event_bell.hpp"
#include "yawscan/daemon/session_tap.hpp"
#include "yawscan/daemon/stream_item.hpp"

namespace yawscan::daemon {

// The rings the assembler consumes; any may be null (that device is disabled).
struct AssemblerInputs {
  SpscRing<LmsLine>* lines = nullptr;
  SpscRing<DriveSample>* drive = nullptr;
  SpscRing<IndexEdge>* index = nullptr;
  SpscRing<WheelSample>* wheels = nullptr;
  SpscRing<GyroSample>* gyro = nullptr;
  SpscRing<InclineSample>* incline = nullptr;
  SpscRing<SonarSample>* sonar = nullptr;
};
AssemblerInputs inputs_of(LmsLink* lms, CanLink* can, GpioLink* gpio);

// Where its products go; any may be null (not wanted).
struct AssemblerOutputs {
  CloudPool* clouds = nullptr;
  SpscRing<StreamItem>* stream = nullptr;
  EventBell* stream_bell = nullptr;  // rung after each line's points (wakes the stream server)
  SessionTap* tap = nullptr;
};

class Assembler {
 public:
  Assembler(const config::YawscanConfig& config, AssemblerInputs in, AssemblerOutputs out);

  // `now`: the step's time; `clock`: reads the time after a line's points are handed on (the
  // latency figure; replay passes null).
  void step(core::MonoTime now, RtLog& log, core::MonoTime (*clock)() = nullptr);
  // After the thread has stopped: the lines still waiting, then the scan in progress.
  void finish(core::MonoTime now, RtLog& log);

  // Stops (true) or resumes using LMS lines (`scan stop` / `scan start`): while paused, lines
  // are taken from the ring and counted, not used, not recorded. Any thread.
  void set_paused(bool paused) { paused_.store(paused, std::memory_order_relaxed); }
  bool paused() const { return paused_.load(std::memory_order_relaxed); }

  const DriveTracker& drive() const { return drive_; }
  nlohmann::json status(core::MonoTime now) const;  // any thread

 private:
  static constexpr std::size_t kMaxPending = 8;
  std::size_t take_base_samples();
  bool ready(const LmsLine& line, core::MonoTime now) const;
  void process(const LmsLine& line, RtLog& log, core::MonoTime (*clock)());
  void publish_odometry();
  void stream_line(const LmsLine& line, const core::LineResult& r,
                   std::span<const core::CloudPoint> points);
  void push_marker(StreamItem::Kind kind, const StreamMarker& m);

  AssemblerInputs in_;
  AssemblerOutputs out_;
  core::Nanos line_wait_;
  DriveTracker drive_;
  core::DeadReckoning odometry_;
  core::PoseBuffer poses_;
  core::MoveCompensator compensator_;
  core::ScanBuilder builder_;
  // Lines waiting for the drive and the odometry to cover them (oldest first).
  std::array<LmsLine, kMaxPending> pending_{};
  std::size_t pending_count_ = 0;
  // One line's decoded beams and points (fixed storage).
  std::array<float, drivers::lms::kMaxValues> ranges_{};
  std::array<float, drivers::lms::kMaxValues> intensities_{};
  std::array<core::MonoTime, drivers::lms::kMaxValues> times_{};
  std::array<core::CloudPoint, drivers::lms::kMaxValues> points_{};
  std::array<bool, drivers::lms::kMaxValues> shadow_scratch_{};
  core::ShadowFilterConfig shadow_;
  core::LatencyHistogram latency_{core::Nanos{10'000}, 10'000};  // 10 us bins up to 100 ms
  core::MonoTime latency_published_{};
  std::atomic<bool> paused_{false};
  std::int64_t stream_scan_ = -1;  // the scan the stream is in (-1: none started)
  StreamMarker stream_end_{};      // its end marker so far (the last line's pose, points)

  struct Stats {
    std::atomic<double> x_m{0.0}, y_m{0.0}, z_m{0.0}, yaw_rad{0.0}, distance_m{0.0}, bias{0.0};
    std::atomic<double> pitch_rad{0.0}, roll_rad{0.0};
    std::atomic<std::int64_t> pose_time_ns{0};
    std::atomic<std::uint64_t> wheel_samples{0}, gyro_samples{0}, incline_samples{0},
        sonar_samples{0};
    std::array<std::atomic<float>, 24> sonar_m{};  // latest range per sonar; NaN: no echo
    std::atomic<std::size_t> sonars{0};            // highest sonar index seen + 1
    // Lines and points.
    std::atomic<std::uint64_t> lines{0}, lines_used{0}, lines_empty{0}, lines_no_drive{0},
        lines_no_pose{0}, lines_extrapolated{0}, lines_overflow{0}, lines_paused{0};
    std::atomic<std::uint64_t> points{0}, beams_out_of_range{0}, beams_shadowed{0},
        stream_dropped{0};
    std::atomic<std::int64_t> max_pose_gap_ns{0};
    std::atomic<std::size_t> lines_waiting{0};
    std::atomic<std::uint64_t> scans{0}, partial_scans{0}, no_cloud_points{0}, full_points{0};
    std::atomic<double> drive_deg{0.0};
    std::atomic<std::int64_t> latency_p50_ns{0}, latency_p99_ns{0}, latency_max_ns{0};
    std::atomic<std::uint64_t> latency_count{0};
  };
  Stats stats_;
};

}  // namespace yawscan::daemon
