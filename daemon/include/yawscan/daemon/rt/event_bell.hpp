// A doorbell from a hard-timed producer to a consumer that sleeps in epoll (the stream server):
// an eventfd the producer writes only when the consumer has armed it before sleeping, so a busy
// consumer costs the producer one atomic exchange, and a sleeping one a single non-blocking
// write(2). A ring between the consumer's arm() and its wait is never lost.
#pragma once

#include <atomic>
#include <cstdint>

#include "yawscan/drivers/unique_fd.hpp"

namespace yawscan::daemon {

class EventBell {
 public:
  EventBell();  // the eventfd (non-blocking, close-on-exec); fd() < 0 if the kernel refused

  void ring();  // producer, after handing data on

  // Consumer: arm() before checking for data a last time and sleeping on fd(); clear() after
  // waking on it.
  void arm();
  void clear();
  int fd() const { return fd_.get(); }
  std::uint64_t writes() const { return writes_.load(std::memory_order_relaxed); }

 private:
  drivers::UniqueFd fd_;
  std::atomic<bool> armed_{true};
  std::atomic<std::uint64_t> writes_{0};
};

}  // namespace yawscan::daemon
