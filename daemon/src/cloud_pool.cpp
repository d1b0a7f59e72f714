// CloudPool (see header).
#include "yawscan/daemon/cloud_pool.hpp"

#include <algorithm>

namespace yawscan::daemon {

CloudPool::CloudPool(std::size_t clouds, std::size_t max_points, std::size_t max_lines)
    : free_(std::max<std::size_t>(clouds, 1)), finished_(std::max<std::size_t>(clouds, 1)) {
  clouds = std::min(std::max<std::size_t>(clouds, 1), local_.size());
  for (std::size_t i = 0; i < clouds; ++i) {
    auto c = std::make_unique<core::Cloud>();
    c->reserve(max_points, max_lines);
    local_[local_count_.fetch_add(1, std::memory_order_relaxed)] = c.get();
    clouds_.push_back(std::move(c));
  }
}

core::Cloud* CloudPool::acquire() {
  if (const std::size_t n = local_count_.load(std::memory_order_relaxed); n > 0) {
    local_count_.store(n - 1, std::memory_order_relaxed);
    return local_[n - 1];
  }
  core::Cloud* c = nullptr;
  return free_.try_pop(c) ? c : nullptr;
}

void CloudPool::finish(core::Cloud* cloud) {
  // Cannot be full: the ring holds as many entries as there are clouds.
  if (!finished_.try_push(cloud)) discard(cloud);
}

void CloudPool::discard(core::Cloud* cloud) {
  cloud->clear();
  const std::size_t n = local_count_.load(std::memory_order_relaxed);
  local_[n] = cloud;
  local_count_.store(n + 1, std::memory_order_relaxed);
}

core::Cloud* CloudPool::next_finished() {
  core::Cloud* c = nullptr;
  return finished_.try_pop(c) ? c : nullptr;
}

core::Cloud* CloudPool::wait_finished(core::Nanos timeout) {
  core::Cloud* c = nullptr;
  return finished_.wait_pop_for(c, timeout) ? c : nullptr;
}

void CloudPool::release(core::Cloud* cloud) {
  cloud->clear();
  (void)free_.try_push(cloud);  // room for every cloud
}

}  // namespace yawscan::daemon
