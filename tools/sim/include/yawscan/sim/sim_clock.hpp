// The simulator's clock: CLOCK_MONOTONIC, the daemon's own (drivers/clock.hpp) — the simulated
// devices live on the same host, so their timestamps compare directly.
#pragma once

#include "yawscan/drivers/clock.hpp"

namespace yawscan::sim {

inline core::MonoTime sim_now() { return drivers::mono_now(); }
using drivers::sleep_until;

}  // namespace yawscan::sim
