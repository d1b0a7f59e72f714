// The simulated LMS 291 on a pseudo-terminal: a thread reads the host's bytes from the pty
// master, feeds an LmsDevice and writes its answers paced at 10 bits per byte at the device's
// current baud, so the pty behaves like the wire. Bytes the host sends at a baud other than the
// device's are lost, as on a real line. The host opens slave_path() (or link_path, a symlink).
#pragma once

#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>

#include "yawscan/core/error.hpp"
#include "yawscan/drivers/unique_fd.hpp"
#include "yawscan/sim/lms_device.hpp"

namespace yawscan::sim {

class LmsPty {
 public:
  struct Counters {
    std::uint64_t bytes_in = 0;
    std::uint64_t bytes_lost_baud = 0;  // arrived at the wrong baud
    std::uint64_t bytes_out = 0;
    std::uint64_t scans_sent = 0;
    std::uint64_t scans_dropped = 0;
    std::uint64_t scans_stalled = 0;  // withheld by the stall fault
    std::uint64_t bytes_flipped = 0;
    std::uint64_t bytes_dropped = 0;
    std::uint64_t garbage_bursts = 0;
    std::uint64_t unplugs = 0;
  };

  static core::Expected<std::unique_ptr<LmsPty>> open(LmsDeviceConfig config, const LmsScene& scene,
                                                      std::string link_path = "",
                                                      LmsFaults faults = {});
  ~LmsPty();

  void start();  // powers the device on and starts the thread
  void stop();

  std::string slave_path() const {
    std::lock_guard lock(mutex_);
    return slave_path_;
  }
  const std::string& path() const { return link_path_.empty() ? slave_path_ : link_path_; }
  Counters counters() const;
  // Copies of the last scans sent (newest last), for comparing with what a host decoded.
  std::vector<ScanRecord> recent_scans() const;
  lms::Baud baud() const;

 private:
  LmsPty(LmsDeviceConfig config, const LmsScene& scene, LmsFaults faults);
  core::Expected<void> create_pty();  // a new pty pair (and link); the old one is gone
  void unplug();                      // closes the pty and removes the link
  void run();

  LmsDevice device_;
  LmsFaults faults_;
  std::mt19937 rng_;
  drivers::UniqueFd master_;
  drivers::UniqueFd slave_keepalive_;  // so the master never sees EIO while no host is open
  std::string slave_path_;
  std::string link_path_;
  mutable std::mutex mutex_;  // device_ and counters_ vs. the accessors (not a hard-timed thread)
  Counters counters_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace yawscan::sim
