// HeartbeatMonitor (see header).
#include "yawscan/daemon/heartbeat_monitor.hpp"

namespace yawscan::daemon {

HeartbeatMonitor::Verdict HeartbeatMonitor::check(core::MonoTime now,
                                                  std::span<const std::uint64_t> heartbeats) {
  Verdict v;
  if (entries_.size() != heartbeats.size()) {
    entries_.assign(heartbeats.size(), Entry{});
    for (std::size_t i = 0; i < heartbeats.size(); ++i)
      entries_[i] = Entry{heartbeats[i], now, false};
    return v;
  }
  for (std::size_t i = 0; i < heartbeats.size(); ++i) {
    Entry& e = entries_[i];
    if (heartbeats[i] != e.value) {
      e.value = heartbeats[i];
      e.changed = now;
      if (e.stalled) v.recovered.push_back(i);
      e.stalled = false;
    } else if (now - e.changed > stall_timeout_) {
      if (!e.stalled) v.newly_stalled.push_back(i);
      e.stalled = true;
    }
    if (e.stalled) {
      v.stalled.push_back(i);
      v.all_alive = false;
    }
  }
  return v;
}

}  // namespace yawscan::daemon
