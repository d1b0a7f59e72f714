// The product's one time type: nanoseconds on CLOCK_MONOTONIC, as a std::chrono time point.
// core/ never reads the clock; callers pass times in (daemon/ reads it, see rt/clock.hpp).
#pragma once

#include <chrono>
#include <cstdint>

namespace yawscan::core {

// A clock tag for CLOCK_MONOTONIC. It has no now(): reading time is the daemon's job.
struct MonoClock {
  using rep = std::int64_t;
  using period = std::nano;
  using duration = std::chrono::duration<rep, period>;
  using time_point = std::chrono::time_point<MonoClock>;
  static constexpr bool is_steady = true;
};

using Nanos = MonoClock::duration;
using MonoTime = MonoClock::time_point;

constexpr MonoTime mono_from_ns(std::int64_t ns) { return MonoTime{Nanos{ns}}; }
constexpr std::int64_t to_ns(MonoTime t) { return t.time_since_epoch().count(); }
constexpr double to_seconds(Nanos d) { return std::chrono::duration<double>(d).count(); }

}  // namespace yawscan::core
