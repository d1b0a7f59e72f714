// A hard-timed pipeline thread: applies its ThreadSpec to itself, pre-faults its stack, then
// runs its step on a PeriodicLoop with its own RtLog, until asked to stop. The step must not
// allocate, lock or block (see docs/architecture.md).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "yawscan/config/sections.hpp"
#include "yawscan/daemon/rt/periodic_loop.hpp"
#include "yawscan/daemon/rt/rt_log.hpp"
#include "yawscan/daemon/rt/thread_setup.hpp"

namespace yawscan::daemon {

class RtThread {
 public:
  using Step = std::function<void(core::MonoTime now, RtLog& log)>;

  // With `doorbell`, the step also runs as soon as it rings (rt/doorbell.hpp).
  RtThread(std::string name, config::ThreadSpec spec, std::size_t log_capacity,
           std::size_t prefault_stack_bytes, Step step = {}, Doorbell* doorbell = nullptr);
  ~RtThread();
  RtThread(const RtThread&) = delete;
  RtThread& operator=(const RtThread&) = delete;

  // Spawns the thread and returns once it has applied its spec (what it got is returned).
  ThreadSetupResult start();
  void request_stop() { stop_.store(true, std::memory_order_release); }
  // Waits until the thread has left its loop; false if it did not within `timeout` (it is then
  // detached, so the process can still exit).
  bool join_for(std::chrono::milliseconds timeout);

  const std::string& name() const { return name_; }
  const config::ThreadSpec& spec() const { return spec_; }
  const ThreadSetupResult& setup() const { return setup_; }
  const LoopCounters& counters() const { return loop_.counters(); }
  bool running() const { return running_.load(std::memory_order_acquire); }
  RtLog& log() { return log_; }

 private:
  void body();

  std::string name_;
  config::ThreadSpec spec_;
  std::size_t prefault_stack_bytes_;
  Step step_;
  RtLog log_;
  PeriodicLoop loop_;
  ThreadSetupResult setup_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::mutex mutex_;  // start-up and exit hand-shakes only, never inside the loop
  std::condition_variable cv_;
  bool set_up_ = false;
  bool exited_ = false;
  std::thread thread_;
};

}  // namespace yawscan::daemon
