// The daemon's link to the scanDrive's GPIO lines (docs/protocols.md "GPIO lines"). Two sides:
//  * rx_step() runs on the hard-timed gpio_rx thread every cycle: a non-blocking read of the
//    index pulse's edges (kernel or simulator timestamps) into a bounded ring, counting edges,
//    edges lost on the way (sequence gaps) and ring drops. It never allocates, locks or blocks.
//  * a normal-priority session thread opens the chip (gpio.backend), requests the lines by name
//    (outputs first, at the values last asked for), hands the chip to gpio_rx, and reopens it
//    every gpio.reconnect_ms when it is missing or has vanished.
// The drive-enable and lamp outputs are set from any normal thread; stop() leaves them off.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "yawscan/config/sections.hpp"
#include "yawscan/core/error.hpp"
#include "yawscan/core/time.hpp"
#include "yawscan/daemon/rt/rt_log.hpp"
#include "yawscan/daemon/rt/spsc_ring.hpp"
#include "yawscan/drivers/gpio/gpio_chip.hpp"

namespace yawscan::daemon {

// One index-pulse edge, as handed to the assembler.
struct IndexEdge {
  core::MonoTime time{};  // when the edge happened (CLOCK_MONOTONIC, the kernel's stamp)
  bool rising = true;
  // The link's count of index edges since start, lost ones included: a gap here means edges
  // were lost on the way (counted in lost_edges). It runs on across a reconnect, where the edges
  // missed while the chip was away leave no gap (the outage is counted in reconnects).
  std::uint64_t seq = 0;
};

struct GpioCounters {
  std::atomic<std::uint64_t> edges{0};          // edges read
  std::atomic<std::uint64_t> lost_edges{0};     // sequence gaps (edges that never arrived)
  std::atomic<std::uint64_t> future_stamps{0};  // stamped later than the reading cycle's time
  std::atomic<std::uint64_t> reconnects{0};
  std::atomic<std::uint64_t> open_failures{0};
  std::atomic<std::int64_t> last_edge_ns{0};  // the last edge's stamp
  std::atomic<std::int64_t> period_ns{0};     // between the last two edges
  std::atomic<std::int64_t> max_delay_ns{0};  // from an edge's stamp to the cycle that read it
};

class GpioLink {
 public:
  explicit GpioLink(const config::GpioConfig& config);
  ~GpioLink();
  GpioLink(const GpioLink&) = delete;
  GpioLink& operator=(const GpioLink&) = delete;

  void start();  // the session thread (nothing when gpio.enabled is false)
  void stop();   // drives the outputs off, releases the lines, joins the session thread

  // The gpio_rx thread's step (hard-timed).
  void rx_step(core::MonoTime now, RtLog& log);
  SpscRing<IndexEdge>& ring() { return ring_; }

  // Normal threads only. The value is remembered and applied on every (re)connect; an error
  // says why it could not be driven now (no such line configured, chip not connected, I/O).
  core::Expected<void> set_enable(bool on);
  core::Expected<void> set_lamp(bool on);

  nlohmann::json status() const;
  const GpioCounters& counters() const { return counters_; }

 private:
  enum State : int { kIdle, kConnected, kLost, kDisabled };
  enum Output : std::size_t { kEnable = 0, kLamp = 1 };

  void session();
  bool connect();
  void disconnect(bool outputs_off);  // under chip_mutex_
  core::Expected<void> set_output(Output which, bool on);
  void set_error(const std::string& e);

  config::GpioConfig config_;
  SpscRing<IndexEdge> ring_;
  GpioCounters counters_;

  // Shared between the two sides.
  std::atomic<int> state_{kIdle};
  std::atomic<bool> rx_busy_{false};
  std::atomic<drivers::gpio::GpioChip*> rx_chip_{nullptr};
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<drivers::gpio::LineHandle> index_handle_{0};

  // gpio_rx side only.
  std::uint64_t rx_generation_ = 0;
  std::uint64_t last_chip_seq_ = 0;  // of the current session
  std::uint64_t link_seq_ = 0;
  std::array<drivers::gpio::GpioEdge, 32> edges_{};

  // Session and setters (normal threads).
  mutable std::mutex chip_mutex_;  // chip_, handles_, error_; never taken by gpio_rx
  std::unique_ptr<drivers::gpio::GpioChip> chip_;
  std::array<int, 2> handles_{-1, -1};         // output line handles (-1: not requested)
  std::array<std::atomic<bool>, 2> wanted_{};  // the values asked for
  std::array<std::atomic<bool>, 2> driven_{};  // the values on the lines now
  std::string error_;
  bool connected_before_ = false;  // session thread: a later connection is a reconnect
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace yawscan::daemon
