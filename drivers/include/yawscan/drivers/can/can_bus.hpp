// A CAN bus as the daemon sees it, with two backends behind one interface:
//  * SocketCAN: an AF_CAN raw socket on a named interface, CAN_RAW filters, kernel receive
//    timestamps (SO_TIMESTAMPNS), kernel drop counts (SO_RXQ_OVFL), error frames and bus-off;
//  * the user-space bus of the simulator (for kernels without CAN): the same can_frame bytes and
//    a hub timestamp over a local SOCK_SEQPACKET socket (wire format in user_can_wire.hpp).
// receive() never blocks or allocates: it is called from the hard-timed can_rx thread.
#pragma once

#include <atomic>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "yawscan/core/error.hpp"
#include "yawscan/drivers/can/can_types.hpp"

namespace yawscan::drivers::can {

// Accepts a frame when (frame_id & mask) == (id & mask), as CAN_RAW_FILTER does.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = CAN_SFF_MASK;
};

struct CanBusStats {
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> sent{0};
  std::atomic<std::uint64_t> send_failed{0};
  std::atomic<std::uint64_t> overflow_drops{0};  // frames the kernel (or hub) dropped for us
  std::atomic<std::uint64_t> error_frames{0};
  std::atomic<std::uint64_t> bus_off{0};           // bus-off error frames seen
  std::atomic<std::uint32_t> last_error_class{0};  // CAN_ERR_* bits of the last error frame
};

struct ReceiveResult {
  std::size_t count = 0;  // frames written to `out`
  int error = 0;          // errno of a failure that needs the bus reopened (0: fine)
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  virtual int fd() const = 0;
  // Data frames pending now, oldest first; error frames are counted, not returned.
  virtual ReceiveResult receive(std::span<CanRx> out) = 0;
  virtual core::Expected<void> send(const can_frame& frame) = 0;
  virtual const std::string& describe() const = 0;  // "socketcan can0", "user bus sim"
  const CanBusStats& stats() const { return stats_; }

 protected:
  void count_error_frame(const can_frame& frame);  // error classes and bus-off into stats_
  CanBusStats stats_;
};

bool matches(std::span<const CanFilter> filters, const can_frame& frame);  // empty: all

core::Expected<std::unique_ptr<CanBus>> open_socketcan(const std::string& interface,
                                                       std::vector<CanFilter> filters);
core::Expected<std::unique_ptr<CanBus>> open_user_can(const std::string& bus,
                                                      std::vector<CanFilter> filters);

}  // namespace yawscan::drivers::can
