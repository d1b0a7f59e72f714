// The daemon's link to the LMS 291. Two sides:
//  * rx_step() runs on the hard-timed lms_rx thread every cycle: a non-blocking read of the
//    port, the framer, B0 decoding and timestamping into preallocated storage, and a push of
//    the decoded scan into a bounded ring. It never allocates, locks or blocks; it detects
//    stalls (no scan for lms.stall_periods scan periods) and a vanished device (EIO, hang-up).
//  * a normal-priority session thread does everything slow: open the port, find the unit at any
//    baud, switch baud, configure units/mode/variant, start the stream, and hand the port to
//    lms_rx; it recovers stalls and reconnects, and on stop returns the unit to 9600.
// The two meet only through atomics (the state, a busy flag, counters).
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "yawscan/config/sections.hpp"
#include "yawscan/daemon/rt/doorbell.hpp"
#include "yawscan/daemon/rt/rt_log.hpp"
#include "yawscan/daemon/rt/spsc_ring.hpp"
#include "yawscan/drivers/lms/lms_host.hpp"
#include "yawscan/drivers/lms/lms_timestamps.hpp"

namespace yawscan::daemon {

// One decoded scan with its times, as handed to the assembler.
struct LmsLine {
  std::uint64_t seq = 0;
  core::MonoTime received{};  // when lms_rx read the telegram's last byte
  drivers::lms::ScanTiming timing;
  drivers::lms::CountWord count;
  drivers::lms::MeasuringMode mode = drivers::lms::MeasuringMode::k8mFieldsDazzle;
  std::uint8_t status = 0;
  std::array<std::uint16_t, drivers::lms::kMaxValues> raw{};
};

struct LmsCounters {
  std::atomic<std::uint64_t> bytes{0};
  std::atomic<std::uint64_t> telegrams{0};
  std::atomic<std::uint64_t> scans{0};
  std::atomic<std::uint64_t> bad_scans{0};  // framed but not a decodable B0
  std::atomic<std::uint64_t> checksum_errors{0};
  std::atomic<std::uint64_t> resyncs{0};
  std::atomic<std::uint64_t> stalls{0};
  std::atomic<std::uint64_t> reconnects{0};
  std::atomic<std::int64_t> last_scan_ns{0};
  std::atomic<std::int64_t> max_jitter_ns{0};
};

class LmsLink {
 public:
  explicit LmsLink(const config::LmsConfig& config);
  ~LmsLink();

  void start();  // the session thread
  void stop();   // takes the port back, stops the stream, returns the unit to 9600

  // The lms_rx thread's step (hard-timed).
  void rx_step(core::MonoTime now, RtLog& log);

  SpscRing<LmsLine>& ring() { return ring_; }
  // Rung after every line pushed (the assembler wakes for it); set before the threads start.
  void set_doorbell(Doorbell* doorbell) { doorbell_ = doorbell; }
  nlohmann::json status() const;

 private:
  enum State : int { kIdle, kStreaming, kStalled, kLost };

  void session();
  bool connect();
  void hand_over();
  void take_back();  // waits until rx_step is out of the port
  void set_error(const std::string& e);
  core::Nanos scan_period() const;

  config::LmsConfig config_;
  SpscRing<LmsLine> ring_;
  Doorbell* doorbell_ = nullptr;
  LmsCounters counters_;

  // Shared: the state machine between the two sides.
  std::atomic<int> state_{kIdle};
  std::atomic<bool> rx_busy_{false};
  std::atomic<int> fd_{-1};
  std::atomic<std::uint64_t> generation_{0};

  // lms_rx side only.
  std::uint64_t rx_generation_ = 0;
  drivers::lms::Framer framer_;
  drivers::lms::LmsTimestamper stamper_;
  drivers::lms::Scan scan_;
  LmsLine line_;
  std::array<std::uint8_t, 2048> buf_{};
  std::uint64_t framer_bad_seen_ = 0;
  std::uint64_t framer_resync_seen_ = 0;
  // Published by the session before hand-over (read by rx after the generation changes).
  drivers::lms::Variant variant_{180, 100};
  std::uint32_t baud_ = 9600;
  drivers::lms::MeasuringMode mode_ = drivers::lms::MeasuringMode::k8mFieldsDazzle;

  // Session side.
  std::unique_ptr<drivers::lms::LmsHost> host_;
  mutable std::mutex info_mutex_;  // info_ and error_ for status(); never taken by lms_rx
  nlohmann::json info_;
  std::string error_;
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace yawscan::daemon
