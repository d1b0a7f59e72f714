// GpioLink (see header).
#include "yawscan/daemon/gpio_link.hpp"

#include <spdlog/spdlog.h>

#include "yawscan/daemon/rt/clock.hpp"

namespace yawscan::daemon {

namespace gpio = drivers::gpio;
using namespace std::chrono_literals;

namespace {

const char* state_name(int s) {
  switch (s) {
    case 0:
      return "connecting";
    case 1:
      return "connected";
    case 2:
      return "lost";
    case 3:
      return "disabled";
  }
  return "?";
}

}  // namespace

GpioLink::GpioLink(const config::GpioConfig& config)
    : config_(config), ring_(static_cast<std::size_t>(config.ring_capacity)) {
  if (!config_.enabled) state_.store(kDisabled);
}

GpioLink::~GpioLink() { stop(); }

void GpioLink::start() {
  if (!config_.enabled || running_.exchange(true)) return;
  connected_before_ = false;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "gpio_session");
    session();
  });
}

void GpioLink::stop() {
  if (running_.exchange(false)) {
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  std::lock_guard lock(chip_mutex_);
  for (auto& w : wanted_) w.store(false);
  disconnect(true);
  state_.store(config_.enabled ? kIdle : kDisabled);
}

void GpioLink::set_error(const std::string& e) {
  std::lock_guard lock(chip_mutex_);
  if (!e.empty() && e != error_) spdlog::warn("gpio: {}", e);
  error_ = e;
}

void GpioLink::disconnect(bool outputs_off) {
  state_.store(kIdle);
  while (rx_busy_.load()) std::this_thread::yield();  // gpio_rx is out of the chip after this
  rx_chip_.store(nullptr);
  if (chip_ && outputs_off && !chip_->lost()) {
    for (std::size_t i = 0; i < handles_.size(); ++i) {
      if (handles_[i] >= 0)
        (void)chip_->set_output(static_cast<gpio::LineHandle>(handles_[i]), false);
    }
  }
  chip_.reset();  // releases the lines
  handles_ = {-1, -1};
  for (auto& d : driven_) d.store(false);
}

bool GpioLink::connect() {
  const auto backend = config_.backend == config::GpioBackend::kGpiod
                           ? gpio::GpioBackendKind::kGpiod
                           : gpio::GpioBackendKind::kUser;
  auto fail = [&](const std::string& what) {
    counters_.open_failures.fetch_add(1);
    set_error(what);
    return false;
  };
  auto chip = gpio::open_gpio_chip(backend, config_.chip);
  if (!chip) return fail(chip.error().message);
  // Outputs first, at the values asked for (off unless set_enable() said otherwise), so the
  // enable line is at a defined level as soon as the chip is open.
  const std::array<const std::string*, 2> names{&config_.enable_line, &config_.lamp_line};
  std::array<int, 2> handles{-1, -1};
  std::array<bool, 2> initial{false, false};
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i]->empty()) continue;
    initial[i] = wanted_[i].load();
    auto h = (*chip)->request_output(*names[i], initial[i]);
    if (!h) {
      return fail((i == kEnable ? "drive-enable output: " : "lamp output: ") + h.error().message);
    }
    handles[i] = static_cast<int>(*h);
  }
  const auto edge = config_.index_edge == config::Edge::kRising ? gpio::EdgeSelect::kRising
                                                                : gpio::EdgeSelect::kFalling;
  auto index = (*chip)->request_edges(config_.index_line, edge);
  if (!index) return fail("index input: " + index.error().message);

  std::lock_guard lock(chip_mutex_);
  chip_ = std::move(*chip);
  handles_ = handles;
  for (std::size_t i = 0; i < handles_.size(); ++i) {
    if (handles_[i] < 0) continue;
    driven_[i].store(initial[i]);
    // set_enable()/set_lamp() may have asked for another value while the lines were requested.
    const bool want = wanted_[i].load();
    if (want != initial[i] && chip_->set_output(static_cast<gpio::LineHandle>(handles_[i]), want)) {
      driven_[i].store(want);
    }
  }
  index_handle_.store(*index);
  rx_chip_.store(chip_.get());
  generation_.fetch_add(1);
  // Counted before the state says so: whoever sees "connected" sees the count too.
  if (connected_before_) counters_.reconnects.fetch_add(1);
  connected_before_ = true;
  state_.store(kConnected);
  if (!error_.empty()) spdlog::info("gpio: chip '{}' connected", config_.chip);
  error_.clear();
  return true;
}

void GpioLink::session() {
  auto wait = [&](std::chrono::milliseconds d) {
    std::unique_lock lock(wake_mutex_);
    wake_.wait_for(lock, d, [&] { return !running_.load(); });
  };
  while (running_.load()) {
    const int s = state_.load();
    if (s == kConnected) {
      bool lost = false;
      {
        std::lock_guard lock(chip_mutex_);
        lost = chip_ && chip_->lost();
      }
      if (lost) {
        state_.store(kLost);
      } else {
        wait(50ms);
      }
      continue;
    }
    if (s == kLost) {
      {
        std::lock_guard lock(chip_mutex_);
        disconnect(false);
      }
      set_error("GPIO chip '" + config_.chip + "' vanished; reopening it every " +
                std::to_string(config_.reconnect_ms) + " ms");
      continue;
    }
    if (!connect()) wait(std::chrono::milliseconds(config_.reconnect_ms));
  }
}

void GpioLink::rx_step(core::MonoTime now, RtLog& log) {
  if (state_.load(std::memory_order_acquire) != kConnected) return;
  rx_busy_.store(true);
  if (state_.load() != kConnected) {  // taken back between the two loads
    rx_busy_.store(false);
    return;
  }
  if (const auto g = generation_.load(std::memory_order_acquire); g != rx_generation_) {
    rx_generation_ = g;  // a new session: the chip's sequence starts again at 1
    last_chip_seq_ = 0;
  }
  gpio::GpioChip* chip = rx_chip_.load();
  const gpio::LineHandle index = index_handle_.load(std::memory_order_relaxed);
  for (int chunk = 0; chunk < 4; ++chunk) {  // bounded: at most 128 edges per cycle
    const std::size_t n = chip->read_edges(edges_);
    for (std::size_t i = 0; i < n; ++i) {
      const gpio::GpioEdge& e = edges_[i];
      if (e.line != index) continue;
      const bool same_session = last_chip_seq_ != 0;
      const std::uint64_t step = e.seq > last_chip_seq_ ? e.seq - last_chip_seq_ : 1;
      if (step > 1) counters_.lost_edges.fetch_add(step - 1, std::memory_order_relaxed);
      last_chip_seq_ = e.seq;
      link_seq_ += step;
      ring_.try_push(IndexEdge{e.time, e.rising, link_seq_});
      counters_.edges.fetch_add(1, std::memory_order_relaxed);
      const std::int64_t t = core::to_ns(e.time);
      const std::int64_t previous = counters_.last_edge_ns.exchange(t, std::memory_order_relaxed);
      if (same_session) counters_.period_ns.store(t - previous, std::memory_order_relaxed);
      const std::int64_t delay = (now - e.time).count();
      if (delay < 0) {
        counters_.future_stamps.fetch_add(1, std::memory_order_relaxed);
      } else if (delay > counters_.max_delay_ns.load(std::memory_order_relaxed)) {
        counters_.max_delay_ns.store(delay, std::memory_order_relaxed);
      }
    }
    if (n < edges_.size()) break;
  }
  if (chip->lost()) {
    log.log(now, config::LogLevel::kError, "GPIO chip lost after {} index edges; reopening",
            counters_.edges.load(std::memory_order_relaxed));
    state_.store(kLost);
  }
  rx_busy_.store(false);
}

core::Expected<void> GpioLink::set_output(Output which, bool on) {
  const bool enable = which == kEnable;
  const std::string& line = enable ? config_.enable_line : config_.lamp_line;
  const std::string what = enable ? "the drive enable" : "the status lamp";
  if (!config_.enabled) {
    return core::make_error(core::ErrorCode::kUnavailable,
                            "gpio.enabled is false: " + what + " is not driven");
  }
  if (line.empty()) {
    return core::make_error(core::ErrorCode::kInvalidArgument,
                            std::string(enable ? "gpio.enable_line" : "gpio.lamp_line") +
                                " is empty: no output is configured for " + what);
  }
  wanted_[which].store(on);
  std::lock_guard lock(chip_mutex_);
  if (!chip_ || state_.load() != kConnected || handles_[which] < 0) {
    return core::make_error(core::ErrorCode::kUnavailable,
                            "GPIO chip '" + config_.chip + "' is not connected" +
                                (error_.empty() ? std::string() : " (" + error_ + ")") + "; " +
                                what + " goes " + (on ? "on" : "off") + " when it is");
  }
  auto ok = chip_->set_output(static_cast<gpio::LineHandle>(handles_[which]), on);
  if (!ok) {
    error_ = ok.error().message;
    return ok;
  }
  driven_[which].store(on);
  return {};
}

core::Expected<void> GpioLink::set_enable(bool on) { return set_output(kEnable, on); }
core::Expected<void> GpioLink::set_lamp(bool on) { return set_output(kLamp, on); }

nlohmann::json GpioLink::status() const {
  const core::MonoTime now = mono_now();
  const int state = state_.load();
  const std::uint64_t edges = counters_.edges.load();
  const std::int64_t period = counters_.period_ns.load();
  auto line_or_null = [](const std::string& l) {
    return l.empty() ? nlohmann::json(nullptr) : nlohmann::json(l);
  };
  nlohmann::json j = {
      {"enabled", config_.enabled},
      {"backend", config_.backend == config::GpioBackend::kGpiod ? "gpiod" : "user"},
      {"chip", config_.chip},
      {"state", !config_.enabled  ? "disabled"
                : running_.load() ? state_name(state)
                                  : "stopped"},
      {"lines",
       {{"index", config_.index_line},
        {"index_edge", config_.index_edge == config::Edge::kRising ? "rising" : "falling"},
        {"enable", line_or_null(config_.enable_line)},
        {"lamp", line_or_null(config_.lamp_line)}}},
      {"edges", edges},
      {"lost_edges", counters_.lost_edges.load()},
      {"future_stamps", counters_.future_stamps.load()},
      {"ring_dropped", ring_.counters().dropped},
      {"reconnects", counters_.reconnects.load()},
      {"open_failures", counters_.open_failures.load()},
      {"last_edge_age_s",
       edges == 0 ? nlohmann::json(nullptr)
                  : nlohmann::json(
                        core::to_seconds(now - core::mono_from_ns(counters_.last_edge_ns.load())))},
      {"period_s", period > 0 ? nlohmann::json(core::to_seconds(core::Nanos{period}))
                              : nlohmann::json(nullptr)},
      {"rate_hz",
       period > 0 ? nlohmann::json(1e9 / static_cast<double>(period)) : nlohmann::json(nullptr)},
      {"max_delay_ms", static_cast<double>(counters_.max_delay_ns.load()) / 1e6},
  };
  std::lock_guard lock(chip_mutex_);
  auto output = [&](Output o) {
    return handles_[o] < 0 ? nlohmann::json(nullptr) : nlohmann::json(driven_[o].load());
  };
  j["outputs"] = {{"enable", output(kEnable)}, {"lamp", output(kLamp)}};
  j["wanted"] = {{"enable", wanted_[kEnable].load()}, {"lamp", wanted_[kLamp].load()}};
  j["error"] = error_;
  return j;
}

}  // namespace yawscan::daemon
