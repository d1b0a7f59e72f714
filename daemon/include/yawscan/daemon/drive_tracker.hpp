// The scanDrive as the assembler sees it: each encoder sample's time aligned from the drive's
// clock to CLOCK_MONOTONIC (core::DeviceClock), the angle unwrapped across revolutions and lost
// frames, a short history to interpolate the angle at any recent time, and the check of the
// encoder zero against every index pulse (a mismatch, or a revolution without a pulse, is counted
// and logged). step() runs on the hard-timed assembler thread: fixed storage, no allocation.
#pragma once

#include <array>
#include <atomic>
#include <optional>

#include <nlohmann/json.hpp>

#include "yawscan/config/sections.hpp"
#include "yawscan/core/angle_history.hpp"
#include "yawscan/core/device_clock.hpp"
#include "yawscan/daemon/can_samples.hpp"
#include "yawscan/daemon/gpio_link.hpp"
#include "yawscan/daemon/rt/rt_log.hpp"
#include "yawscan/daemon/rt/spsc_ring.hpp"
#include "yawscan/daemon/session_tap.hpp"

namespace yawscan::daemon {

class DriveTracker {
 public:
  explicit DriveTracker(const config::ScanDriveConfig& config);

  // Pops what the rings hold (shown to `tap` if set). Either ring may be null (its device is
  // disabled). Returns how many items it popped.
  std::size_t step(core::MonoTime now, SpscRing<DriveSample>* drive, SpscRing<IndexEdge>* index,
                   RtLog& log, SessionTap* tap = nullptr);
  // The unwrapped drive angle (rad) at host time `t`, between the oldest and newest sample kept
  // (about 1 s: lines that waited, or an assembler delayed by a loaded machine, still find their
  // angles). Assembler thread only.
  std::optional<double> angle_at(core::MonoTime t) const { return history_.angle_at(t); }
  const core::AngleHistory& history() const { return history_; }

  nlohmann::json status(core::MonoTime now) const;  // any thread

 private:
  void add(const DriveSample& s, RtLog& log);
  void check_index(const IndexEdge& e, RtLog& log);
  void check_missing_index(core::MonoTime now, RtLog& log);

  config::ScanDriveConfig config_;
  core::DeviceClock clock_;
  core::AngleHistory history_{1024};
  bool have_angle_ = false;
  double last_raw_rad_ = 0.0;
  double unwrapped_rad_ = 0.0;
  std::array<IndexEdge, 16> pending_{};  // edges newer than the newest sample
  std::size_t pending_count_ = 0;
  bool index_seen_ = false;
  double last_index_rad_ = 0.0;  // unwrapped angle at the last index pulse

  struct Stats {
    std::atomic<std::uint64_t> samples{0};
    std::atomic<std::uint64_t> clock_restarts{0};
    std::atomic<bool> locked{false};
    std::atomic<double> drift_ppm{0.0};
    std::atomic<std::int64_t> offset_ns{0};
    std::atomic<std::int64_t> last_delay_ns{0};
    std::atomic<std::int64_t> max_delay_ns{0};
    std::atomic<std::int64_t> last_time_ns{0};  // aligned time of the newest sample
    std::atomic<double> last_angle_rad{0.0};    // unwrapped angle of the newest sample
    std::atomic<double> speed_rad_s{0.0};
    std::atomic<std::uint64_t> index_edges{0};
    std::atomic<std::uint64_t> index_checked{0};
    std::atomic<std::uint64_t> index_unchecked{0};  // too old or too new for the history
    std::atomic<std::uint64_t> index_mismatches{0};
    std::atomic<std::uint64_t> index_missing{0};
    std::atomic<double> index_last_error_rad{0.0};
    std::atomic<double> index_max_error_rad{0.0};
  };
  Stats stats_;
};

}  // namespace yawscan::daemon
