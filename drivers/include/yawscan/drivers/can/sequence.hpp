// The 8-bit sequence counter every periodic yawscan CAN frame carries: tells lost frames
// (a forward gap), repeats and a sender that restarted (a jump backwards) apart.
#pragma once

#include <cstdint>

namespace yawscan::drivers::can {

struct SequenceCounts {
  std::uint64_t frames = 0;
  std::uint64_t lost = 0;      // frames missing between two received ones
  std::uint64_t repeated = 0;  // the same counter twice in a row
  std::uint64_t restarts = 0;  // a jump backwards: the sender restarted or frames reordered
};

class SequenceTracker {
 public:
  // Counts `seq`; returns the frames lost just before it (0 when in order).
  std::uint32_t update(std::uint8_t seq) {
    ++counts_.frames;
    if (!started_) {
      started_ = true;
      last_ = seq;
      return 0;
    }
    const auto gap = static_cast<std::uint8_t>(seq - last_ - 1);  // wraps at 256
    last_ = seq;
    if (gap == 0xFF) {
      ++counts_.repeated;
      return 0;
    }
    if (gap >= 0x80) {  // more than half the counter's range "ahead": really behind
      ++counts_.restarts;
      return 0;
    }
    counts_.lost += gap;
    return gap;
  }
  void reset() { started_ = false; }
  const SequenceCounts& counts() const { return counts_; }

 private:
  SequenceCounts counts_;
  std::uint8_t last_ = 0;
  bool started_ = false;
};

}  // namespace yawscan::drivers::can
