// Faults the simulated LMS 291 can inject, from the command line or a test: damaged bytes on the
// wire, garbage bursts, stalls of the scan stream, dazzled and no-return values, and unplugging
// (the pty vanishes, and after a while a new one appears at the same link path, with the unit
// powered up again). All random choices come from one seeded generator: runs repeat.
#pragma once

#include <cstdint>

namespace yawscan::sim {

struct LmsFaults {
  double flip_probability = 0;  // per byte sent: one random bit flipped
  double drop_probability = 0;  // per byte sent: the byte is lost
  double garbage_every_s = 0;   // a burst of 1-32 random bytes between telegrams this often
  double stall_every_s = 0;     // the scan stream stops for stall_for_s this often
  double stall_for_s = 0;
  double dazzle_fraction = 0;     // values reported dazzled
  double no_return_fraction = 0;  // values reported as no return
  double unplug_every_s = 0;      // the device vanishes for unplug_for_s this often
  double unplug_for_s = 0;
  std::uint32_t seed = 1;

  bool any_wire_fault() const {
    return flip_probability > 0 || drop_probability > 0 || garbage_every_s > 0;
  }
};

}  // namespace yawscan::sim
