// What both CanBus backends share: filter matching and error-frame accounting (see can_bus.hpp).
#include "yawscan/drivers/can/can_bus.hpp"

#include <linux/can/error.h>

namespace yawscan::drivers::can {

bool matches(std::span<const CanFilter> filters, const can_frame& frame) {
  if (filters.empty()) return true;
  const std::uint32_t id = frame_id(frame);
  for (const CanFilter& f : filters) {
    if ((id & f.mask) == (f.id & f.mask)) return true;
  }
  return false;
}

void CanBus::count_error_frame(const can_frame& frame) {
  stats_.error_frames.fetch_add(1, std::memory_order_relaxed);
  stats_.last_error_class.store(frame.can_id & CAN_ERR_MASK, std::memory_order_relaxed);
  if (frame.can_id & CAN_ERR_BUSOFF) stats_.bus_off.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace yawscan::drivers::can
