// LmsLink (see header).
#include "yawscan/daemon/lms_link.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>

#include "yawscan/daemon/rt/clock.hpp"

namespace yawscan::daemon {

namespace lms = drivers::lms;
using namespace std::chrono_literals;

namespace {

lms::Variant to_variant(config::LmsVariant v) {
  switch (v) {
    case config::LmsVariant::k180x1:
      return {180, 100};
    case config::LmsVariant::k180x05:
      return {180, 50};
    case config::LmsVariant::k100x1:
      return {100, 100};
    case config::LmsVariant::k100x05:
      return {100, 50};
    case config::LmsVariant::k100x025:
      return {100, 25};
  }
  return {180, 100};
}

const char* state_name(int s) {
  switch (s) {
    case 0:
      return "connecting";
    case 1:
      return "streaming";
    case 2:
      return "stalled";
    case 3:
      return "lost";
  }
  return "?";
}

}  // namespace

LmsLink::LmsLink(const config::LmsConfig& config)
    : config_(config),
      ring_(static_cast<std::size_t>(config.ring_capacity)),
      framer_(lms::FrameSource::kDevice, config.any_status_family),
      stamper_(lms::LmsTimingConfig{
          core::Nanos{static_cast<std::int64_t>(config.internal_delay_us) * 1000}, {}}) {}

LmsLink::~LmsLink() { stop(); }

void LmsLink::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "lms_session");
    session();
  });
}

void LmsLink::stop() {
  if (running_.exchange(false)) {
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  take_back();
  if (host_) {
    // Leave the unit as it is found at power-up: values on request, 9600 baud. Not cancelled
    // (the session is gone), but quick: one try each, so a vanished unit costs < 1 s.
    host_->set_cancel(nullptr);
    lms::HostTimeouts quick;
    quick.tries = 1;
    quick.reply = 300ms;
    quick.mode_change = 300ms;
    quick.settle = 0ms;
    host_->set_timeouts(quick);
    (void)host_->stop_stream();
    (void)host_->set_baud(lms::Baud::k9600);
    host_.reset();
  }
  fd_.store(-1);
}

void LmsLink::take_back() {
  int expected = kStreaming;
  state_.compare_exchange_strong(expected, kIdle);
  while (rx_busy_.load()) std::this_thread::yield();  // rx_step is out of the port after this
}

void LmsLink::set_error(const std::string& e) {
  std::lock_guard lock(info_mutex_);
  error_ = e;
}

core::Nanos LmsLink::scan_period() const {
  // The unit sends a scan every k revolutions, or less often when the line cannot keep up.
  const double k = variant_.resolution_cdeg == 100 ? 1 : variant_.resolution_cdeg == 50 ? 2 : 4;
  const double span = k / 75.0;
  const double line = static_cast<double>(10 + 2 * variant_.values()) * 10.0 / baud_;
  return core::Nanos{static_cast<std::int64_t>(std::ceil(line / span) * span * 1e9)};
}

void LmsLink::hand_over() {
  baud_ = host_->port().baud();
  fd_.store(host_->port().fd());
  generation_.fetch_add(1);
  state_.store(kStreaming);  // publishes variant_, baud_, mode_ to rx_step
  set_error("");
}

bool LmsLink::connect() {
  auto port = drivers::SerialPort::open(config_.device, 9600);
  if (!port) {
    set_error(port.error().message);
    return false;
  }
  host_ = std::make_unique<lms::LmsHost>(std::move(*port));
  host_->set_cancel(&running_);
  auto fail = [&](const std::string& step, const core::Error& e) {
    set_error(step + ": " + e.message);
    host_.reset();
    return false;
  };
  const lms::Baud order[] = {lms::Baud::k38400, lms::Baud::k19200, lms::Baud::k500000};
  if (auto b = host_->find_unit(order); !b) return fail("looking for the unit", b.error());
  if (auto ok = host_->set_baud(static_cast<lms::Baud>(config_.baud)); !ok)
    return fail("baud", ok.error());
  const auto units = config_.units == config::LmsUnits::kMm ? lms::Units::kMm : lms::Units::kCm;
  mode_ = static_cast<lms::MeasuringMode>(config_.measuring_mode);
  if (auto ok = host_->ensure_mode_and_units(mode_, units); !ok)
    return fail("configuration", ok.error());
  auto v = host_->set_variant(to_variant(config_.variant));
  if (!v) return fail("variant", v.error());
  variant_ = *v;
  auto info = host_->read_info();
  if (!info) return fail("status", info.error());
  {
    std::lock_guard lock(info_mutex_);
    info_ = {{"type", info->type},
             {"firmware", info->status.software_version},
             {"baud", static_cast<std::uint32_t>(info->baud)},
             {"variant", std::to_string(variant_.angle_deg) + "x" +
                             (variant_.resolution_cdeg == 100  ? "1"
                              : variant_.resolution_cdeg == 50 ? "0.5"
                                                               : "0.25")},
             {"units", units == lms::Units::kMm ? "mm" : "cm"},
             {"measuring_mode", config_.measuring_mode}};
  }
  if (auto ok = host_->start_stream(); !ok) return fail("starting the stream", ok.error());
  return true;
}

void LmsLink::session() {
  bool streamed_before = false;
  auto wait = [&](std::chrono::milliseconds d) {
    std::unique_lock lock(wake_mutex_);
    wake_.wait_for(lock, d, [&] { return !running_.load(); });
  };
  while (running_.load()) {
    const int s = state_.load();
    if (s == kStreaming) {
      wait(100ms);
      continue;
    }
    while (rx_busy_.load()) std::this_thread::yield();
    if (s == kStalled) {
      // Restart the stream; if the unit does not answer, start again from the port.
      if (host_ && host_->stop_stream() && host_->start_stream()) {
        hand_over();
        continue;
      }
      set_error("stream stalled and could not be restarted");
      state_.store(kLost);
      continue;
    }
    if (s == kLost) {
      host_.reset();
      fd_.store(-1);
      state_.store(kIdle);
      continue;
    }
    if (connect()) {
      if (streamed_before) counters_.reconnects.fetch_add(1);
      streamed_before = true;
      hand_over();
    } else {
      wait(std::chrono::milliseconds(config_.reconnect_ms));
    }
  }
}

void LmsLink::rx_step(core::MonoTime now, RtLog& log) {
  if (state_.load(std::memory_order_acquire) != kStreaming) return;
  rx_busy_.store(true);
  if (state_.load() != kStreaming) {  // taken back between the two loads
    rx_busy_.store(false);
    return;
  }
  if (const auto g = generation_.load(std::memory_order_acquire); g != rx_generation_) {
    // A new stream: fresh framer and clock.
    rx_generation_ = g;
    framer_.reset();
    stamper_.reset();
    counters_.last_scan_ns.store(core::to_ns(now), std::memory_order_relaxed);
  }
  const int fd = fd_.load(std::memory_order_relaxed);
  auto sink = [&](lms::Framer::Event e, const lms::Frame& f) {
    if (e != lms::Framer::Event::kTelegram) return;
    counters_.telegrams.fetch_add(1, std::memory_order_relaxed);
    if (f.command != lms::kScanData) return;
    if (!lms::decode_scan(f, scan_)) {
      counters_.bad_scans.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    line_.seq = counters_.scans.fetch_add(1, std::memory_order_relaxed) + 1;
    line_.received = now;
    line_.timing = stamper_.stamp(now, f.raw.size(), baud_, scan_.count, variant_);
    line_.count = scan_.count;
    line_.mode = mode_;
    line_.status = scan_.status.raw;
    std::copy_n(scan_.raw.begin(), scan_.count.values, line_.raw.begin());
    if (ring_.try_push(line_) && doorbell_ != nullptr) doorbell_->ring();  // the assembler
    counters_.last_scan_ns.store(core::to_ns(now), std::memory_order_relaxed);
    const auto jitter = line_.timing.raw_jitter.count();
    if (jitter > counters_.max_jitter_ns.load(std::memory_order_relaxed)) {
      counters_.max_jitter_ns.store(jitter, std::memory_order_relaxed);
    }
  };
  for (int chunk = 0; chunk < 8; ++chunk) {  // bounded: at most 16 KiB per cycle
    const ssize_t n = ::read(fd, buf_.data(), buf_.size());
    if (n > 0) {
      counters_.bytes.fetch_add(static_cast<std::uint64_t>(n), std::memory_order_relaxed);
      framer_.feed(std::span<const std::uint8_t>(buf_.data(), static_cast<std::size_t>(n)), sink);
      if (static_cast<std::size_t>(n) < buf_.size()) break;
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) break;
    log.log(now, config::LogLevel::kError,
            "LMS port lost (read returned {}, errno {}); reconnecting", n, errno);
    state_.store(kLost);
    break;
  }
  const auto& fc = framer_.counters();
  counters_.checksum_errors.fetch_add(fc.checksum_errors - framer_bad_seen_,
                                      std::memory_order_relaxed);
  counters_.resyncs.fetch_add(fc.resyncs - framer_resync_seen_, std::memory_order_relaxed);
  framer_bad_seen_ = fc.checksum_errors;
  framer_resync_seen_ = fc.resyncs;
  if (state_.load(std::memory_order_relaxed) == kStreaming) {
    const core::Nanos silent =
        now - core::mono_from_ns(counters_.last_scan_ns.load(std::memory_order_relaxed));
    if (silent > config_.stall_periods * scan_period() + 100ms) {
      counters_.stalls.fetch_add(1, std::memory_order_relaxed);
      log.log(now, config::LogLevel::kWarn, "LMS stream stalled: no scan for {} ms; restarting it",
              silent.count() / 1'000'000);
      state_.store(kStalled);
    }
  }
  rx_busy_.store(false);
}

nlohmann::json LmsLink::status() const {
  const core::MonoTime now = mono_now();
  nlohmann::json j = {
      {"device", config_.device},
      {"state", state_name(state_.load())},
      {"bytes", counters_.bytes.load()},
      {"telegrams", counters_.telegrams.load()},
      {"scans", counters_.scans.load()},
      {"bad_scans", counters_.bad_scans.load()},
      {"checksum_errors", counters_.checksum_errors.load()},
      {"resyncs", counters_.resyncs.load()},
      {"stalls", counters_.stalls.load()},
      {"reconnects", counters_.reconnects.load()},
      {"ring_dropped", ring_.counters().dropped},
      {"max_jitter_ms", static_cast<double>(counters_.max_jitter_ns.load()) / 1e6},
      {"last_scan_age_s", counters_.scans.load() == 0
                              ? nlohmann::json(nullptr)
                              : nlohmann::json(core::to_seconds(
                                    now - core::mono_from_ns(counters_.last_scan_ns.load())))},
  };
  std::lock_guard lock(info_mutex_);
  j["unit"] = info_;
  j["error"] = error_;
  return j;
}

}  // namespace yawscan::daemon
