// Scan timing for a spinning-mirror scanner (the LMS 291: 75 Hz). Each telegram gives a raw
// time for the end of its sweep: reception time minus line time minus the sensor's internal
// delay. Reception only ever adds delay (scheduling, USB batching), never removes it, and sweeps
// lie on the mirror's revolution grid, so ScanClock fits a line to the LOWER ENVELOPE of
// (revolution number, raw time) over a sliding window and reports the sweep end on that line:
// reception jitter does not reach the points, and the mirror's true period (which drifts from
// the nominal by the sensor's clock error) is estimated. A telegram delayed by more than a period
// minus early_margin cannot be told from one of the next revolution and is timed one (or more)
// revolutions late. Fixed storage; no allocation per update.
#pragma once

#include <cstdint>
#include <vector>

#include "yawscan/core/time.hpp"

namespace yawscan::core {

struct ScanClockConfig {
  Nanos nominal_period{13'333'333};   // 1 / 75 Hz
  std::size_t window = 512;           // telegrams in the fit (6.8 s at 75 Hz)
  std::size_t bins = 16;              // lower-envelope points per fit (one minimum per bin)
  Nanos early_margin{1'000'000};      // delays up to (period - this) are told from revolutions
  Nanos relock_threshold{2'000'000};  // "late" for the relock rule below
  std::size_t relock_after = 16;      // this many late telegrams in a row restart the clock
};

struct ScanTime {
  MonoTime sweep_end{};         // smoothed end of the sweep
  std::int64_t revolution = 0;  // revolutions since the clock (re)started
  Nanos period{0};              // the estimated mirror period
  Nanos raw_minus_fit{0};       // how late this telegram's raw time was (its reception jitter)
                                // (the fit passes through the window's earliest telegram, so >= 0)
  bool restarted = false;       // this telegram (re)started the clock
};

class ScanClock {
 public:
  explicit ScanClock(ScanClockConfig config = {});
  ScanTime update(MonoTime raw_sweep_end);
  void reset();

 private:
  void refit();

  ScanClockConfig config_;
  std::vector<std::int64_t> revs_;  // ring of revolution numbers
  std::vector<std::int64_t> raws_;  // ring of raw times (ns, relative to origin_)
  std::size_t count_ = 0;
  std::size_t head_ = 0;
  std::size_t late_streak_ = 0;
  MonoTime origin_{};
  bool started_ = false;
  double period_ns_ = 0;
  double phase_ns_ = 0;  // fit: raw(rev) = phase + rev * period
};

// When beam `angle_deg` (0..180 in the scanner's frame) of revolution `revolution` of a
// `revolutions`-revolution scan was measured, relative to the end of the scan's last sweep.
// The mirror sweeps 180 deg in half a period, from 0 to 180 deg.
Nanos beam_offset(double angle_deg, int revolution, int revolutions, Nanos period);

}  // namespace yawscan::core
