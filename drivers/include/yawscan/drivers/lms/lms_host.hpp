// The host side of an LMS 2xx session over a SerialPort: find the unit (at any baud), switch
// the baud, read type/status/configuration, set the variant and the measuring mode/units (only
// when they differ), start and stop the continuous stream. Each command waits for the ACK and
// for its reply (skipping streamed B0s), resends on NAK or silence, and treats 92h as a refusal.
// The reply is what counts: a missing ACK byte (real units send it within 60 ms) is tolerated,
// as sicktoolbox does, since while streaming it may queue behind a long B0.
// Not for a hard-timed thread: it blocks on the port with timeouts.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <span>
#include <string>

#include "yawscan/drivers/lms/lms_framer.hpp"
#include "yawscan/drivers/lms/lms_messages.hpp"
#include "yawscan/drivers/serial_port.hpp"

namespace yawscan::drivers::lms {

struct HostTimeouts {
  std::chrono::milliseconds reply{1000};          // ordinary replies
  std::chrono::milliseconds mode_change{3000};    // 20h operating-mode switches
  std::chrono::milliseconds config_write{15000};  // 77h: EEPROM write
  std::chrono::milliseconds settle{250};          // after a baud switch, before the next command
  int tries = 3;
};

struct UnitInfo {
  Baud baud = Baud::k9600;
  std::string type;
  StatusBlock status;
  ConfigBlock config;
};

class LmsHost {
 public:
  explicit LmsHost(SerialPort port, HostTimeouts timeouts = {})
      : port_(std::move(port)), timeouts_(timeouts) {}

  // Looks for the unit at the port's current baud, then at each of `order`: sends 20 25 (which
  // also stops a stream left running) and waits for A0. Leaves the port at the unit's baud.
  core::Expected<Baud> find_unit(std::span<const Baud> order);
  core::Expected<void> set_baud(Baud baud);  // 20 4x, answered at the old speed, then switch
  core::Expected<std::string> read_type();
  core::Expected<StatusBlock> read_status();
  core::Expected<ConfigBlock> read_config();
  core::Expected<UnitInfo> read_info();
  core::Expected<Variant> set_variant(Variant v);  // the variant in force afterwards
  // Writes the configuration only when the measuring mode or the units differ (EEPROM wear).
  // Returns true when it wrote.
  core::Expected<bool> ensure_mode_and_units(MeasuringMode mode, Units units);
  core::Expected<void> set_operating_mode(OperatingMode mode);
  core::Expected<void> start_stream() { return set_operating_mode(OperatingMode::kContinuous); }
  core::Expected<void> stop_stream() { return set_operating_mode(OperatingMode::kOnRequest); }

  // Sends `request` and returns the first reply telegram with code `reply_code` (copied).
  core::Expected<Bytes> transact(const Bytes& request, std::uint8_t reply_code,
                                 std::chrono::milliseconds timeout);

  // Reads for up to `timeout`, calling on_frame for each telegram framed; false on timeout.
  core::Expected<bool> read_frames(std::chrono::milliseconds timeout,
                                   const std::function<bool(const Frame&)>& on_frame);

  // While *keep_going is true the host works; once it turns false every wait ends early with
  // kUnavailable ("cancelled"), so an owner can stop promptly.
  void set_cancel(const std::atomic<bool>* keep_going) { keep_going_ = keep_going; }
  void set_timeouts(const HostTimeouts& timeouts) { timeouts_ = timeouts; }

  SerialPort& port() { return port_; }
  const FramerCounters& framer_counters() const { return framer_.counters(); }

 private:
  core::Expected<void> switch_port(Baud baud);

  bool cancelled() const { return keep_going_ != nullptr && !keep_going_->load(); }

  SerialPort port_;
  HostTimeouts timeouts_;
  const std::atomic<bool>* keep_going_ = nullptr;
  Framer framer_{FrameSource::kDevice};
};

}  // namespace yawscan::drivers::lms
