// Decides whether the pipeline is alive: each hard-timed thread's heartbeat must advance within
// the stall timeout. Pure logic (times come in), so the watchdog policy is unit-tested.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "yawscan/core/time.hpp"

namespace yawscan::daemon {

class HeartbeatMonitor {
 public:
  explicit HeartbeatMonitor(core::Nanos stall_timeout) : stall_timeout_(stall_timeout) {}

  struct Verdict {
    bool all_alive = true;
    std::vector<std::size_t> stalled;        // indices silent for longer than the timeout
    std::vector<std::size_t> newly_stalled;  // stalled since the last check
    std::vector<std::size_t> recovered;      // beating again since the last check
  };

  // `heartbeats[i]` is thread i's counter now. A new or resized set starts fresh at `now`.
  Verdict check(core::MonoTime now, std::span<const std::uint64_t> heartbeats);
  void reset() { entries_.clear(); }

 private:
  struct Entry {
    std::uint64_t value = 0;
    core::MonoTime changed{};
    bool stalled = false;
  };
  core::Nanos stall_timeout_;
  std::vector<Entry> entries_;
};

}  // namespace yawscan::daemon
