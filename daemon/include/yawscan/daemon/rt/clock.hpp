// The one place that reads CLOCK_MONOTONIC (core/ only receives times).
#pragma once

#include <time.h>

#include "yawscan/core/time.hpp"

namespace yawscan::daemon {

inline core::MonoTime mono_now() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return core::mono_from_ns(static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
}

inline timespec to_timespec(core::MonoTime t) {
  const std::int64_t ns = core::to_ns(t);
  return timespec{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

}  // namespace yawscan::daemon
