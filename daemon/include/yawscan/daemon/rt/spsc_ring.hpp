// The bounded single-producer single-consumer ring every pipeline hand-off uses. It wraps
// moodycamel's BlockingReaderWriterCircularBuffer and exposes only what cannot allocate:
// storage is reserved in the constructor, try_push never allocates or blocks, and a full ring
// refuses the newest item and counts it (drop-newest: the producer never touches the
// consumer's end). Non-real-time consumers may sleep in wait_pop_for().
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <utility>

#include <readerwriterqueue/readerwritercircularbuffer.h>

namespace yawscan::daemon {

struct RingCounters {
  std::uint64_t pushed = 0;
  std::uint64_t dropped = 0;  // refused because the ring was full
  std::uint64_t popped = 0;
  std::size_t size = 0;
  std::size_t capacity = 0;
};

template <class T>
class SpscRing {
 public:
  explicit SpscRing(std::size_t capacity) : queue_(capacity), capacity_(capacity) {}
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer side. False (and counted) when full.
  bool try_push(const T& item) { return count_push(queue_.try_enqueue(item)); }
  bool try_push(T&& item) { return count_push(queue_.try_enqueue(std::move(item))); }

  // Consumer side.
  bool try_pop(T& out) { return count_pop(queue_.try_dequeue(out)); }
  template <class Rep, class Period>
  bool wait_pop_for(T& out, std::chrono::duration<Rep, Period> timeout) {
    return count_pop(queue_.wait_dequeue_timed(out, timeout));
  }

  std::size_t capacity() const { return capacity_; }
  std::size_t size_approx() const { return queue_.size_approx(); }

  // Readable from any thread.
  RingCounters counters() const {
    return RingCounters{pushed_.load(std::memory_order_relaxed),
                        dropped_.load(std::memory_order_relaxed),
                        popped_.load(std::memory_order_relaxed), queue_.size_approx(), capacity_};
  }

 private:
  bool count_push(bool ok) {
    (ok ? pushed_ : dropped_).fetch_add(1, std::memory_order_relaxed);
    return ok;
  }
  bool count_pop(bool ok) {
    if (ok) popped_.fetch_add(1, std::memory_order_relaxed);
    return ok;
  }

  moodycamel::BlockingReaderWriterCircularBuffer<T> queue_;
  std::size_t capacity_;
  std::atomic<std::uint64_t> pushed_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> popped_{0};
};

}  // namespace yawscan::daemon
