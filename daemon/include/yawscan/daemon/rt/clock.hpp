// The daemon's clock: CLOCK_MONOTONIC as read in drivers/clock.hpp.
#pragma once

#include "yawscan/drivers/clock.hpp"

namespace yawscan::daemon {

using drivers::mono_now;
using drivers::to_timespec;

}  // namespace yawscan::daemon
