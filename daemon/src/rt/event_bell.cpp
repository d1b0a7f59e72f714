// EventBell (see header).
#include "yawscan/daemon/rt/event_bell.hpp"

#include <sys/eventfd.h>
#include <unistd.h>

namespace yawscan::daemon {

EventBell::EventBell() : fd_(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK)) {}

void EventBell::ring() {
  // The data pushed before must be visible before the consumer can see the bell unarmed.
  std::atomic_thread_fence(std::memory_order_seq_cst);
  if (!armed_.exchange(false, std::memory_order_seq_cst)) return;
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(fd_.get(), &one, sizeof one);
  writes_.fetch_add(1, std::memory_order_relaxed);
}

void EventBell::arm() {
  armed_.store(true, std::memory_order_seq_cst);
  std::atomic_thread_fence(std::memory_order_seq_cst);
}

void EventBell::clear() {
  std::uint64_t value = 0;
  [[maybe_unused]] const ssize_t n = ::read(fd_.get(), &value, sizeof value);
}

}  // namespace yawscan::daemon
