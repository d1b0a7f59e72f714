// The simulated SICK LMS 291's behaviour, independent of any transport: host bytes in, reply
// bytes out, scans when they are due. It answers as a real unit does (ACK before replies, NAK on
// a bad checksum, 92h for commands not allowed in the current mode, baud changes answered at the
// old speed), keeps B1 and F4 consistent with its state, and times scans by the 75 Hz mirror:
// a scan that completes while the line is still busy is dropped, not queued. Pure: times are
// arguments, so it is tested without a pty.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "yawscan/drivers/lms/lms_framer.hpp"
#include "yawscan/drivers/lms/lms_messages.hpp"
#include "yawscan/sim/lms_faults.hpp"
#include "yawscan/sim/lms_scene.hpp"

namespace yawscan::sim {

namespace lms = drivers::lms;

struct LmsDeviceConfig {
  std::string type_text = "LMS291;S05";
  std::string software_version = "X01.27";
  std::string boot_prom_version = "B01.00";
  lms::Baud power_on_baud = lms::Baud::k9600;
  bool power_on_text = true;      // send the 90h text at power-on
  lms::Variant variant{180, 50};  // at power-up
  lms::Units units = lms::Units::kCm;
  lms::MeasuringMode measuring_mode = lms::MeasuringMode::k8mFieldsDazzle;
  double mirror_hz = 75.0;
  double max_range_m = 80.0;  // nothing returns from farther
  std::string password = "SICK_LMS";
};

// One scan as sent, for scoring: what the ranges were and how they were encoded.
struct ScanRecord {
  double time_s = 0;  // when the sweep of its first beam started
  lms::Variant variant;
  lms::Units units = lms::Units::kCm;
  bool partial = false;
  std::uint8_t partial_index = 0;
  std::vector<std::optional<double>> ranges_m;  // per value; nullopt: no return
  std::vector<std::uint16_t> raw;               // the value words sent
};

class LmsDevice {
 public:
  struct Output {
    lms::Bytes bytes;
    std::optional<lms::Baud> switch_baud_after;  // the device changes speed once these are out
  };

  LmsDevice(LmsDeviceConfig config, const LmsScene& scene);
  // Value faults (dazzle, no return) and scan-stream stalls; wire faults are the runner's.
  void set_faults(const LmsFaults& faults);

  // Power-on: defaults, the device's power-on baud, and the optional 90h text.
  void power_on(std::vector<Output>& out);
  // Bytes from the host, received at the device's current baud.
  void receive(std::span<const std::uint8_t> bytes, double now_s, std::vector<Output>& out);
  // The scan telegram due at `now_s`, if streaming; `line_free_s` is when the line finished
  // (or will finish) sending what came before. Scans that completed while the line was busy
  // are dropped (counted in scans_dropped()).
  std::optional<lms::Bytes> scan_due(double now_s, double line_free_s);
  // When the next scan completes, if streaming (so the runner can sleep until then).
  std::optional<double> next_scan_time() const;

  lms::Baud baud() const { return baud_; }
  lms::OperatingMode operating_mode() const { return mode_; }
  const lms::Variant& variant() const { return variant_; }
  lms::Units units() const { return units_; }
  const std::deque<ScanRecord>& recent_scans() const { return scans_; }
  std::uint64_t scans_sent() const { return scans_sent_; }
  std::uint64_t scans_dropped() const { return scans_dropped_; }
  std::uint64_t scans_stalled() const { return scans_stalled_; }  // withheld by a stall fault
  const lms::FramerCounters& framer_counters() const { return framer_.counters(); }

 private:
  void handle(const lms::Frame& f, double now_s, std::vector<Output>& out);
  void restart(std::vector<Output>& out);  // power-on state without touching the framer
  void reply(std::vector<Output>& out, std::uint8_t code, std::span<const std::uint8_t> data,
             std::optional<lms::Baud> switch_after = std::nullopt);
  lms::StatusBlock status_block() const;
  lms::Bytes build_scan(double start_s, bool partial, std::uint8_t partial_index);
  int revolutions_per_scan() const;
  void start_streaming(double now_s);

  LmsDeviceConfig config_;
  const LmsScene& scene_;
  lms::Framer framer_{lms::FrameSource::kHost};
  lms::Baud baud_;
  lms::OperatingMode mode_ = lms::OperatingMode::kOnRequest;
  lms::Variant variant_;
  lms::Units units_;
  lms::ConfigBlock config_block_;
  bool installation_ = false;
  double next_scan_s_ = 0;        // completion time of the next scan while streaming
  std::uint32_t revolution_ = 0;  // partial-scan counter in 2Ah mode
  std::deque<ScanRecord> scans_;
  std::uint64_t scans_sent_ = 0;
  std::uint64_t scans_dropped_ = 0;
  std::uint64_t scans_stalled_ = 0;
  LmsFaults faults_;
  std::mt19937 rng_{1};
  std::optional<double> epoch_s_;  // first scan time seen: stall windows count from here
};

}  // namespace yawscan::sim
