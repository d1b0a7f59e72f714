// The simulator's clock reads and paced sleeps (CLOCK_MONOTONIC, the daemon's own clock: the
// simulated devices live on the same host, so their timestamps compare directly).
#pragma once

#include <time.h>

#include <cerrno>

#include "yawscan/core/time.hpp"

namespace yawscan::sim {

inline core::MonoTime sim_now() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return core::mono_from_ns(static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
}

inline void sleep_until(core::MonoTime t) {
  const std::int64_t ns = core::to_ns(t);
  const timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace yawscan::sim
