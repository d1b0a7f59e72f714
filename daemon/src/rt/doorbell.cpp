// Doorbell (see header).
#include "yawscan/daemon/rt/doorbell.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <climits>

#include "yawscan/daemon/rt/clock.hpp"

namespace yawscan::daemon {

namespace {

std::uint32_t* word(std::atomic<std::uint32_t>& a) {
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free);
  return reinterpret_cast<std::uint32_t*>(&a);
}

}  // namespace

void Doorbell::ring() {
  rings_.fetch_add(1, std::memory_order_relaxed);
  seq_.fetch_add(1, std::memory_order_seq_cst);
  if (sleeping_.load(std::memory_order_seq_cst)) {
    ::syscall(SYS_futex, word(seq_), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
  }
}

bool Doorbell::wait_until(core::MonoTime deadline) {
  for (;;) {
    const std::uint32_t now_seq = seq_.load(std::memory_order_seq_cst);
    if (now_seq != seen_) {
      seen_ = now_seq;
      return true;
    }
    if (mono_now() >= deadline) return false;
    sleeping_.store(true, std::memory_order_seq_cst);
    const timespec ts = to_timespec(deadline);
    // Sleeps only while the counter still holds what we saw; the timeout is absolute on
    // CLOCK_MONOTONIC (FUTEX_WAIT_BITSET without FUTEX_CLOCK_REALTIME).
    const long r = ::syscall(SYS_futex, word(seq_), FUTEX_WAIT_BITSET_PRIVATE, now_seq, &ts,
                             nullptr, FUTEX_BITSET_MATCH_ANY);
    sleeping_.store(false, std::memory_order_seq_cst);
    if (r != 0 && errno == ETIMEDOUT) {
      const std::uint32_t after = seq_.load(std::memory_order_seq_cst);
      if (after == seen_) return false;
      seen_ = after;
      return true;
    }
    // Woken, EAGAIN (rung before we slept), EINTR or spurious: look again.
  }
}

}  // namespace yawscan::daemon
