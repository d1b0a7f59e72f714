// The one place that reads CLOCK_MONOTONIC (core/ only receives times): the daemon, the
// transports, the simulator and the tools all take their time from here.
#pragma once

#include <time.h>

#include <cerrno>

#include "yawscan/core/time.hpp"

namespace yawscan::drivers {

inline core::MonoTime mono_now() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return core::mono_from_ns(static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
}

inline timespec to_timespec(core::MonoTime t) {
  const std::int64_t ns = core::to_ns(t);
  return timespec{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

// Sleeps until `t` on CLOCK_MONOTONIC (absolute: no drift from late wake-ups).
inline void sleep_until(core::MonoTime t) {
  const timespec ts = to_timespec(t);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace yawscan::drivers
