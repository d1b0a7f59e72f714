// A doorbell between two hard-timed threads: the producer rings it after handing data on (one
// atomic increment, and a FUTEX_WAKE only when the consumer sleeps: never blocks), the consumer's
// periodic loop sleeps until its next deadline OR the ring (FUTEX_WAIT_BITSET with an absolute
// CLOCK_MONOTONIC timeout), so data is handled within the wake-up latency instead of up to a
// period later. A ring between two waits is not lost (the futex compares the counter).
#pragma once

#include <atomic>
#include <cstdint>

#include "yawscan/core/time.hpp"

namespace yawscan::daemon {

class Doorbell {
 public:
  void ring();  // any thread
  // The consumer: returns true as soon as the bell rang (since the last call), false at
  // `deadline`.
  bool wait_until(core::MonoTime deadline);

  std::uint64_t rings() const { return rings_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint32_t> seq_{0};
  std::atomic<bool> sleeping_{false};
  std::uint32_t seen_ = 0;  // consumer only
  std::atomic<std::uint64_t> rings_{0};
};

}  // namespace yawscan::daemon
