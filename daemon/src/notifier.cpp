// Notifier (see header).
#include "yawscan/daemon/notifier.hpp"

#include <systemd/sd-daemon.h>

namespace yawscan::daemon {

Notifier::Notifier() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    watchdog_ = std::chrono::microseconds(static_cast<std::int64_t>(usec));
  }
}

void Notifier::ready(const std::string& status) {
  sd_notifyf(0, "READY=1\nSTATUS=%s", status.c_str());
}

void Notifier::reloading() { sd_notify(0, "RELOADING=1\nSTATUS=reloading configuration"); }

void Notifier::stopping() { sd_notify(0, "STOPPING=1\nSTATUS=stopping"); }

void Notifier::watchdog() {
  sd_notify(0, "WATCHDOG=1");
  watchdog_sent_.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace yawscan::daemon
