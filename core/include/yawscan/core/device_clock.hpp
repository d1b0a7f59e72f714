// Alignment of a device's free-running 32-bit microsecond counter (the scanDrive's) to
// CLOCK_MONOTONIC. Each sample pairs the device's time with the host's reception time; reception
// only ever adds delay (bus arbitration, scheduling), never removes it. DeviceClock unwraps the
// counter, keeps one minimum per bin of samples over a sliding window (the LOWER ENVELOPE),
// fits a line to the minima (offset and drift), and reports each sample on that line, so the
// reception jitter does not reach the aligned times. A device time that jumps against the
// host's (the drive restarted) starts the estimate again. Fixed storage; no allocation per update.
// See docs/drive-timing.md.
#pragma once

#include <cstdint>
#include <vector>

#include "yawscan/core/time.hpp"

namespace yawscan::core {

struct DeviceClockConfig {
  std::size_t window = 2000;  // samples in the fit (2 s at 1 kHz), in `bins` bins
  std::size_t bins = 16;      // lower-envelope points per fit (one minimum per bin)
  // The known shortest reception delay (the frame's time on the bus and in the drive): the
  // envelope is the least-delayed reception, the aligned time is this much before it.
  Nanos min_delay{0};
  // A sample whose device time is off the fit by more than this, against the host's, is a jump:
  // the drive restarted. Immediate when the device time went backwards or ran ahead of the host;
  // when it fell behind (which a long reception delay also looks like), only after
  // `restart_confirm` such samples in a row (a stall's burst of queued frames is shorter).
  Nanos reset_jump{100'000'000};
  std::size_t restart_confirm = 50;
  // A bin minimum this far above the lowest (a bin that a stall delayed throughout) is left out
  // of the drift fit.
  Nanos envelope_tolerance{500'000};
  Nanos min_fit_span{500'000'000};  // device time the envelope spans before drift is fitted
  double max_drift_ppm = 1000;      // a fitted drift beyond this is clamped to it
  std::size_t lock_samples = 1000;  // samples since the (re)start before `locked`
};

struct DeviceTime {
  MonoTime time{};             // when the sample was taken, on CLOCK_MONOTONIC
  Nanos delay{0};              // received - time: this sample's reception delay
  std::int64_t device_us = 0;  // the device counter unwrapped to 64 bits (restarts with the drive)
  Nanos offset{0};             // time - device_us: host clock minus device clock at this sample
  double drift_ppm = 0;        // the device clock's rate against the host's (+: it runs fast)
  bool restarted = false;      // the drive restarted at this sample: the estimate began again
                               // (not set on the very first sample)
  bool locked = false;         // lock_samples since the (re)start, and this sample is not a
                               // suspected jump awaiting confirmation
  bool jump_pending = false;   // behind the host by more than reset_jump: a long reception
                               // delay or a restart awaiting confirmation; timed on the old fit
};

class DeviceClock {
 public:
  explicit DeviceClock(DeviceClockConfig config = {});

  // One sample: the device's counter and the host's reception time of the frame carrying it.
  DeviceTime update(std::uint32_t device_us, MonoTime received);
  // Another device time (within 35 minutes of the last sample's) on CLOCK_MONOTONIC, by the
  // current fit. MonoTime{} before the first sample.
  MonoTime to_host(std::uint32_t device_us) const;
  // Forget everything; the next sample starts afresh (and is not reported as a restart).
  void reset();
  std::uint64_t restarts() const { return restarts_; }  // restarts detected since construction

 private:
  struct Point {  // relative to the origins: device ns, host ns
    std::int64_t x = 0;
    std::int64_t y = 0;
  };
  struct Raw {
    std::uint32_t device_us = 0;
    MonoTime received{};
  };

  void start(std::uint32_t device_us, MonoTime received);
  Point advance(std::uint32_t device_us, MonoTime received);
  void accept(Point p);
  void refit();
  double residual(Point p) const;
  double fit_at(std::int64_t x) const;
  DeviceTime report(Point p) const;
  DeviceTime restart(std::uint32_t device_us, MonoTime received);

  DeviceClockConfig config_;
  std::size_t bin_size_ = 1;
  std::vector<Point> minima_;  // ring of finished bins' minima, oldest at head_
  std::vector<Point> fit_points_;
  std::vector<Raw> pending_;  // samples that fell behind by a jump, awaiting confirmation
  std::size_t minima_count_ = 0;
  std::size_t head_ = 0;
  Point bin_min_{};
  std::size_t bin_fill_ = 0;
  std::size_t pending_count_ = 0;
  std::size_t samples_ = 0;  // since the (re)start
  std::uint64_t restarts_ = 0;
  bool started_ = false;
  std::uint32_t last_raw_ = 0;
  std::int64_t device_us_ = 0;  // last sample's unwrapped counter
  std::int64_t origin_us_ = 0;  // unwrapped counter at the (re)start
  MonoTime origin_host_{};
  double slope_ = 1;  // host ns per device ns
  double phase_ = 0;  // fit: y = phase + slope * x (the envelope of reception times)
};

}  // namespace yawscan::core
