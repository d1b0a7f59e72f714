// systemd's notify protocol through libsystemd (sd_notify): READY, RELOADING, STOPPING (each
// with a STATUS= line) and the watchdog. Without NOTIFY_SOCKET every call is a no-op.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace yawscan::daemon {

class Notifier {
 public:
  Notifier();

  void ready(const std::string& status);
  void reloading();
  void stopping();
  void watchdog();

  // The interval systemd expects WATCHDOG=1 within (WatchdogSec), if it asked for one.
  std::optional<std::chrono::microseconds> watchdog_interval() const { return watchdog_; }
  std::uint64_t watchdog_sent() const { return watchdog_sent_.load(std::memory_order_relaxed); }

 private:
  std::optional<std::chrono::microseconds> watchdog_;
  std::atomic<std::uint64_t> watchdog_sent_{0};  // read by the control thread
};

}  // namespace yawscan::daemon
