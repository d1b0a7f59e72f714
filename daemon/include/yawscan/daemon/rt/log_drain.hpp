// The normal-priority thread that empties every hard-timed thread's RtLog into spdlog.
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "yawscan/daemon/rt/rt_log.hpp"

namespace yawscan::daemon {

// Formats one record ("{}" placeholders) into a string; shared by the drain and its tests.
std::string format_record(const LogRecord& record);

class LogDrain {
 public:
  explicit LogDrain(std::chrono::milliseconds period) : period_(period) {}
  ~LogDrain() { stop(); }

  // Registers a ring under a thread name; allowed before and while running.
  void add(std::string thread_name, RtLog* log);
  void remove(RtLog* log);  // drains what it holds first

  void start();
  void stop();        // drains everything left, then joins
  void drain_once();  // also usable without the thread (tests, shutdown)

 private:
  struct Source {
    std::string name;
    RtLog* log;
  };
  void drain_source(const Source& s);

  std::chrono::milliseconds period_;
  std::mutex mutex_;  // guards sources_; never touched by hard-timed threads
  std::vector<Source> sources_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace yawscan::daemon
