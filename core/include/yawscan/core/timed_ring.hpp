// A fixed-size ring of time-stamped samples in strictly increasing time order, with the lookup
// every history needs: the two samples around a time. Storage is allocated once; add() and
// bracket() never allocate. T has a member `MonoTime time`.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "yawscan/core/time.hpp"

namespace yawscan::core {

template <class T>
class TimedRing {
 public:
  explicit TimedRing(std::size_t capacity) : ring_(std::max<std::size_t>(capacity, 2)) {}

  // Appends a sample; one not newer than the newest is refused (false).
  bool add(const T& sample) {
    if (count_ > 0 && sample.time <= newest().time) return false;
    ring_[head_] = sample;
    head_ = (head_ + 1) % ring_.size();
    count_ = std::min(count_ + 1, ring_.size());
    return true;
  }
  void clear() { count_ = 0; }

  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  // 0: the oldest. The raw index is below 2 size(), so no division is needed.
  const T& get(std::size_t i) const {
    std::size_t j = head_ + ring_.size() - count_ + i;
    if (j >= ring_.size()) j -= ring_.size();
    return ring_[j];
  }
  const T& oldest() const { return get(0); }
  const T& newest() const { return get(count_ - 1); }

  // For oldest().time <= t < newest().time (and size() >= 2): the index i with
  // get(i).time <= t < get(i + 1).time.
  std::size_t bracket(MonoTime t) const {
    std::size_t lo = 0, hi = count_ - 1;
    while (hi - lo > 1) {
      const std::size_t mid = lo + (hi - lo) / 2;
      (get(mid).time <= t ? lo : hi) = mid;
    }
    return lo;
  }

 private:
  std::vector<T> ring_;
  std::size_t head_ = 0;  // next write
  std::size_t count_ = 0;
};

}  // namespace yawscan::core
