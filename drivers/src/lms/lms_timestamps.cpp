// LMS scan timing (see header).
#include "yawscan/drivers/lms/lms_timestamps.hpp"

#include <cmath>

namespace yawscan::drivers::lms {

core::MonoTime ScanTiming::beam_time(std::size_t i) const {
  const double angle = angle_deg(i);
  int revolution_of_beam = revolutions - 1;
  if (revolutions > 1) {
    // Interlaced: the beam's place in the 1 deg raster says which revolution measured it.
    const double fraction = angle - std::floor(angle);
    revolution_of_beam = static_cast<int>(std::lround(fraction * revolutions)) % revolutions;
  }
  return sweep_end + core::beam_offset(angle, revolution_of_beam, revolutions, period);
}

ScanTiming LmsTimestamper::stamp(core::MonoTime rx_end, std::size_t telegram_bytes,
                                 std::uint32_t baud, const CountWord& count,
                                 const Variant& variant) {
  const core::MonoTime raw = rx_end - line_time(telegram_bytes, baud) - config_.internal_delay;
  const core::ScanTime t = clock_.update(raw);
  ScanTiming s;
  s.sweep_end = t.sweep_end;
  s.raw_jitter = t.raw_minus_fit;
  s.period = t.period;
  s.revolution = t.revolution;
  s.restarted = t.restarted;
  if (count.partial) {
    // One revolution's 1 deg raster, offset by k x 0.25 deg.
    s.revolutions = 1;
    s.step_deg = 1.0;
    s.start_deg = variant.start_deg() + count.partial_index * 0.25;
  } else {
    s.revolutions = variant.resolution_cdeg == 100 ? 1 : variant.resolution_cdeg == 50 ? 2 : 4;
    s.step_deg = variant.resolution_cdeg / 100.0;
    s.start_deg = variant.start_deg();
  }
  return s;
}

}  // namespace yawscan::drivers::lms
