// Times for LMS 2xx scans (docs/lms-timing.md). A B0 is stamped when its last byte is read on
// CLOCK_MONOTONIC; its sweep ended one line time (bytes x 10 / baud) plus the sensor's internal
// delay before that; ScanClock then fits that raw time onto the mirror's revolution grid so that
// reception jitter does not reach the points; each beam gets its own time inside the sweep, and
// the beams of an interlaced scan the time of the revolution that measured them.
#pragma once

#include <cstdint>

#include "yawscan/core/scan_clock.hpp"
#include "yawscan/core/time.hpp"
#include "yawscan/drivers/lms/lms_messages.hpp"

namespace yawscan::drivers::lms {

struct LmsTimingConfig {
  // From the end of a sweep to the first byte of its telegram. Half a revolution by default: the
  // mirror's back half (as ARIA's 13 ms from STX to sweep start implies); calibrate per unit.
  core::Nanos internal_delay{6'666'667};
  core::ScanClockConfig clock{};
};

struct ScanTiming {
  core::MonoTime sweep_end{};  // smoothed end of the scan's last sweep
  core::Nanos raw_jitter{0};   // how late this telegram was against the fit
  core::Nanos period{0};       // estimated mirror period
  std::int64_t revolution = 0;
  int revolutions = 1;   // revolutions the scan spans (1; 2 at 0.5 deg; 4 at 0.25 deg)
  double start_deg = 0;  // angle of value 0 in the 180 deg frame
  double step_deg = 1;   // angle between values
  bool restarted = false;

  double angle_deg(std::size_t i) const { return start_deg + static_cast<double>(i) * step_deg; }
  // When value i was measured.
  core::MonoTime beam_time(std::size_t i) const;
};

class LmsTimestamper {
 public:
  explicit LmsTimestamper(LmsTimingConfig config = {}) : config_(config), clock_(config.clock) {}

  // `rx_end`: when the telegram's last byte was read; `telegram_bytes`: its length on the wire.
  ScanTiming stamp(core::MonoTime rx_end, std::size_t telegram_bytes, std::uint32_t baud,
                   const CountWord& count, const Variant& variant);
  void reset() { clock_.reset(); }  // after a reconfiguration or a stream restart

  static core::Nanos line_time(std::size_t bytes, std::uint32_t baud) {
    return core::Nanos{static_cast<std::int64_t>(bytes) * 10'000'000'000LL / baud};
  }

 private:
  LmsTimingConfig config_;
  core::ScanClock clock_;
};

}  // namespace yawscan::drivers::lms
