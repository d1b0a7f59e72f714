// The finished-cloud hand-off between the assembler (hard-timed) and the cloud writer (normal
// priority): every cloud is allocated and reserved at start; the assembler takes empty ones from
// the free ring and passes full ones on through the finished ring (the mapper ring of the
// design); the writer gives them back, cleared. Partial scans the assembler discards stay on its
// side (a local stack). Nothing is allocated after construction; neither side waits on the other.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <vector>

#include "yawscan/core/scan_builder.hpp"
#include "yawscan/daemon/rt/spsc_ring.hpp"

namespace yawscan::daemon {

class CloudPool : public core::CloudSink {
 public:
  CloudPool(std::size_t clouds, std::size_t max_points, std::size_t max_lines);

  // Assembler side (core::CloudSink).
  core::Cloud* acquire() override;
  void finish(core::Cloud* cloud) override;
  void discard(core::Cloud* cloud) override;

  // Writer side.
  core::Cloud* next_finished();                     // null: none
  core::Cloud* wait_finished(core::Nanos timeout);  // null: none within timeout
  void release(core::Cloud* cloud);                 // cleared and back to the free ring

  std::size_t size() const { return clouds_.size(); }
  RingCounters finished_counters() const { return finished_.counters(); }
  std::size_t free_approx() const {  // any thread
    return free_.size_approx() + local_count_.load(std::memory_order_relaxed);
  }

 private:
  std::vector<std::unique_ptr<core::Cloud>> clouds_;
  SpscRing<core::Cloud*> free_;              // writer -> assembler
  SpscRing<core::Cloud*> finished_;          // assembler -> writer
  std::array<core::Cloud*, 64> local_{};     // discarded on the assembler's side
  std::atomic<std::size_t> local_count_{0};  // written by the assembler only; status reads it
};

}  // namespace yawscan::daemon
