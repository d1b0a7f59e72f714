// RtThread (see header).
#include "yawscan/daemon/rt/rt_thread.hpp"

namespace yawscan::daemon {

RtThread::RtThread(std::string name, config::ThreadSpec spec, std::size_t log_capacity,
                   std::size_t prefault_stack_bytes, Step step, Doorbell* doorbell)
    : name_(std::move(name)),
      spec_(std::move(spec)),
      prefault_stack_bytes_(prefault_stack_bytes),
      step_(std::move(step)),
      log_(log_capacity),
      loop_(std::chrono::microseconds(spec_.period_us), nullptr, doorbell) {}

RtThread::~RtThread() {
  request_stop();
  if (thread_.joinable()) thread_.join();
}

ThreadSetupResult RtThread::start() {
  thread_ = std::thread([this] { body(); });
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [this] { return set_up_; });
  return setup_;
}

void RtThread::body() {
  {
    ThreadSetupResult r = apply_thread_spec(name_, spec_, prefault_stack_bytes_);
    std::lock_guard lock(mutex_);
    setup_ = std::move(r);
    set_up_ = true;
    running_.store(true, std::memory_order_release);
  }
  cv_.notify_all();

  std::uint64_t next_overrun_report = 1;
  loop_.run(stop_, [&](core::MonoTime now) {
    if (step_) step_(now, log_);
    const std::uint64_t overruns = loop_.counters().overruns.load(std::memory_order_relaxed);
    if (overruns >= next_overrun_report) {  // throttled: 1st, 10th, 100th, ...
      log_.log(now, config::LogLevel::kWarn, "overrun #{}: {} deadlines missed so far", overruns,
               loop_.counters().missed.load(std::memory_order_relaxed));
      next_overrun_report *= 10;
    }
  });

  running_.store(false, std::memory_order_release);
  {
    std::lock_guard lock(mutex_);
    exited_ = true;
  }
  cv_.notify_all();
}

bool RtThread::join_for(std::chrono::milliseconds timeout) {
  if (!thread_.joinable()) return true;
  request_stop();
  std::unique_lock lock(mutex_);
  if (!cv_.wait_for(lock, timeout, [this] { return exited_; })) {
    lock.unlock();
    thread_.detach();
    return false;
  }
  lock.unlock();
  thread_.join();
  return true;
}

}  // namespace yawscan::daemon
