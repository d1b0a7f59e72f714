// ServoLink (see header).
#include "yawscan/daemon/servo_link.hpp"

#include <pthread.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>

#include "yawscan/daemon/control_protocol.hpp"
#include "yawscan/daemon/rt/clock.hpp"

namespace yawscan::daemon {

namespace mb = drivers::modbus;
using core::ErrorCode;
using namespace std::chrono_literals;

namespace {

const char* state_name(int s) {
  switch (s) {
    case 0:
      return "off";
    case 1:
      return "connecting";
    case 2:
      return "connected";
    case 3:
      return "lost";
  }
  return "?";
}

bool is_link_failure(const core::Error& e) {
  return e.code == ErrorCode::kTimeout || e.code == ErrorCode::kIo || e.code == ErrorCode::kParse ||
         e.code == ErrorCode::kNotFound;
}

}  // namespace

mb::ModbusClientConfig modbus_client_config(const config::ServoConfig& c) {
  mb::ModbusClientConfig m;
  m.transport = c.transport == config::ModbusTransport::kTcp
                    ? mb::ModbusClientConfig::Transport::kTcp
                    : mb::ModbusClientConfig::Transport::kRtu;
  m.host = c.host;
  m.port = c.port;
  m.device = c.device;
  m.baud = c.baud;
  m.parity = c.parity == config::Parity::kNone ? 'N' : c.parity == config::Parity::kOdd ? 'O' : 'E';
  m.slave_id = c.slave_id;
  m.timeout = std::chrono::milliseconds(c.timeout_ms);
  m.retries = c.retries;
  m.max_speed_deg_s = c.max_speed_deg_s;
  return m;
}

ServoLink::ServoLink(const config::ServoConfig& config)
    : config_(config),
      client_config_(modbus_client_config(config)),
      want_enabled_(config.enable_on_start),
      want_speed_deg_s_(config.speed_deg_s) {
  if (std::fabs(want_speed_deg_s_) > config_.max_speed_deg_s) {
    // The loader checks each key alone; a start speed beyond the limit is clipped, and said.
    want_speed_deg_s_ = std::copysign(config_.max_speed_deg_s, want_speed_deg_s_);
    spdlog::warn("servo.speed_deg_s {} exceeds servo.max_speed_deg_s {}; using {}",
                 config.speed_deg_s, config_.max_speed_deg_s, want_speed_deg_s_);
  }
  peer_ = client_config_.transport == mb::ModbusClientConfig::Transport::kTcp
              ? "tcp " + config_.host + ":" + std::to_string(config_.port)
              : "rtu " + config_.device;
  peer_ += " slave " + std::to_string(config_.slave_id);
}

ServoLink::~ServoLink() { stop(); }

void ServoLink::start() {
  if (!config_.enabled || running_.exchange(true)) return;
  state_.store(kConnecting);
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "servo_link");
    run();
  });
}

void ServoLink::stop() {
  if (!running_.exchange(false)) return;
  {
    std::lock_guard lock(wake_mutex_);
    wake_flag_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(client_mutex_);
  if (client_) {
    // Leave the drive stopped: a daemon that is gone must not leave the scanner head turning.
    // One try each, so a vanished amplifier costs at most two timeouts.
    client_->set_retries(0);
    auto speed = client_->set_speed(0.0);
    auto off = client_->set_enabled(false);
    if (speed && off) {
      spdlog::info("servo: set point 0 and drive disabled on stop");
    } else {
      spdlog::warn("servo: could not leave the drive stopped on stop: {}",
                   !speed ? speed.error().message : off.error().message);
    }
    client_.reset();
  }
  state_.store(kOff);
}

void ServoLink::wait_for(std::chrono::milliseconds d) {
  std::unique_lock lock(wake_mutex_);
  wake_.wait_for(lock, d, [&] { return wake_flag_ || !running_.load(); });
  wake_flag_ = false;
}

void ServoLink::note_error(const core::Error& e) {
  std::lock_guard lock(info_mutex_);
  error_ = e.message;
}

void ServoLink::drop_link(const core::Error& e) {
  client_.reset();
  const int before = state_.exchange(kLost);
  note_error(e);
  if (before == kConnected) {
    spdlog::warn("servo: link to {} lost: {}; reconnecting every {} ms", peer_, e.message,
                 config_.reconnect_ms);
  }
}

bool ServoLink::connect() {
  auto c = mb::ModbusClient::open(client_config_);
  std::unique_lock lock(client_mutex_);
  auto fail = [&](const core::Error& e) {
    client_.reset();
    connect_failures_.fetch_add(1);
    if (e.code == ErrorCode::kTimeout) timeouts_.fetch_add(1);
    std::string previous;
    {
      std::lock_guard info(info_mutex_);
      previous = error_;
    }
    if (previous != e.message) spdlog::warn("servo: {}", e.message);  // once per new reason
    note_error(e);
    if (state_.load() == kConnected) state_.store(kLost);
    return false;
  };
  if (!c) return fail(c.error());
  client_ = std::move(*c);
  // The wanted state: the set point first, so an enable never starts at a stale speed.
  bool enable = false;
  double speed = 0.0;
  {
    std::lock_guard info(info_mutex_);
    enable = want_enabled_;
    speed = want_speed_deg_s_;
  }
  if (auto ok = client_->set_speed(speed); !ok) return fail(ok.error());
  if (auto ok = client_->set_enabled(enable); !ok) return fail(ok.error());
  link_failed_.store(false);
  const int before = state_.exchange(kConnected);
  if (before == kLost) reconnects_.fetch_add(1);
  {
    std::lock_guard info(info_mutex_);
    error_.clear();
  }
  spdlog::info("servo: connected to {}; set point {:.1f} deg/s, drive {}", peer_, speed,
               enable ? "enabled" : "disabled");
  return true;
}

void ServoLink::poll() {
  std::unique_lock lock(client_mutex_);
  if (!client_) return;
  if (link_failed_.exchange(false)) {
    std::string e;
    {
      std::lock_guard info(info_mutex_);
      e = error_;
    }
    drop_link(core::Error{ErrorCode::kIo, e});
    return;
  }
  polls_.fetch_add(1);
  auto s = client_->read_status();
  if (!s) {
    poll_failures_.fetch_add(1);
    if (s.error().code == ErrorCode::kTimeout) timeouts_.fetch_add(1);
    drop_link(s.error());
    return;
  }
  lock.unlock();
  std::optional<mb::ServoStatus> before;
  bool new_fault = false;
  {
    std::lock_guard info(info_mutex_);
    before = last_;
    last_ = *s;
    last_poll_ = mono_now();
    // Counted with the status it comes from: status() never shows the fault without its count.
    new_fault = s->fault_code != 0 && (!before || before->fault_code != s->fault_code);
    if (new_fault) faults_.fetch_add(1);
  }
  // One log line per change of what matters to an operator.
  const mb::ServoStatus& now = *s;
  if (new_fault) {
    spdlog::error("servo: amplifier fault {} ({}); the drive is off until `yawscanctl drive reset`",
                  now.fault_code, mb::fault_name(now.fault_code));
  } else if (now.fault_code == 0 && before && before->fault_code != 0) {
    spdlog::info("servo: fault cleared");
  }
  if (!before || before->enabled() != now.enabled()) {
    spdlog::info("servo: power stage {}", now.enabled() ? "enabled" : "disabled");
  }
  if (now.warning() && (!before || !before->warning())) {
    spdlog::warn("servo: temperature warning at {:.1f} °C", now.temperature_c);
  } else if (!now.warning() && before && before->warning()) {
    spdlog::info("servo: temperature back to normal ({:.1f} °C)", now.temperature_c);
  }
  if (now.limited() && (!before || !before->limited())) {
    spdlog::warn("servo: the amplifier clipped the set point to its own limit");
  }
}

void ServoLink::run() {
  while (running_.load()) {
    bool have_client = false;
    {
      std::lock_guard lock(client_mutex_);
      have_client = client_.has_value();
    }
    if (!have_client) {
      if (!connect()) {
        wait_for(std::chrono::milliseconds(config_.reconnect_ms));
        continue;
      }
    }
    poll();
    bool lost = false;
    {
      std::lock_guard lock(client_mutex_);
      lost = !client_.has_value();
    }
    // After a loss, wait before the first reconnect too: a silent amplifier is not hammered.
    wait_for(std::chrono::milliseconds(lost ? config_.reconnect_ms : config_.poll_ms));
  }
}

nlohmann::json ServoLink::status() const {
  nlohmann::json j = {
      {"state", state_name(state_.load())},
      {"peer", peer_},
      {"transport", config_.transport == config::ModbusTransport::kTcp ? "tcp" : "rtu"},
      {"max_speed_deg_s", config_.max_speed_deg_s},
      {"polls", polls_.load()},
      {"poll_failures", poll_failures_.load()},
      {"timeouts", timeouts_.load()},
      {"reconnects", reconnects_.load()},
      {"connect_failures", connect_failures_.load()},
      {"commands", commands_.load()},
      {"command_failures", command_failures_.load()},
  };
  std::lock_guard lock(info_mutex_);
  j["faults"] = faults_.load();  // under the lock that publishes last_ (see poll)
  j["error"] = error_;
  j["enable_requested"] = want_enabled_;
  j["set_point_deg_s"] = want_speed_deg_s_;
  if (last_) {
    const auto& s = *last_;
    j["enabled"] = s.enabled();
    j["actual_speed_deg_s"] = std::round(s.actual_speed_deg_s * 10.0) / 10.0;
    j["temperature_c"] = std::round(s.temperature_c * 10.0) / 10.0;
    j["status_word"] = s.status_word;
    j["bits"] = {{"ready", s.ready()},    {"enabled", s.enabled()}, {"at_speed", s.at_speed()},
                 {"moving", s.moving()},  {"fault", s.fault()},     {"warning", s.warning()},
                 {"limited", s.limited()}};
    j["fault_code"] = s.fault_code;
    j["fault"] = mb::fault_name(s.fault_code);
    j["last_poll_age_s"] = core::to_seconds(mono_now() - last_poll_);
  } else {
    for (const char* k : {"enabled", "actual_speed_deg_s", "temperature_c", "status_word", "bits",
                          "fault_code", "fault", "last_poll_age_s"}) {
      j[k] = nullptr;
    }
  }
  return j;
}

nlohmann::json ServoLink::handle(const nlohmann::json& request) {
  const auto action_it = request.find("action");
  if (action_it == request.end() || !action_it->is_string()) {
    return control_error(
        "drive: needs a string \"action\": status, enable, disable, reset or speed");
  }
  const std::string action = action_it->get<std::string>();
  if (action == "status") {
    nlohmann::json j = status();
    j["ok"] = true;
    return j;
  }
  double deg_s = 0.0;
  if (action == "speed") {
    const auto v = request.find("deg_s");
    if (v == request.end() || !v->is_number()) {
      return control_error("drive speed: needs a number \"deg_s\" (deg/s, signed)");
    }
    deg_s = v->get<double>();
    if (!std::isfinite(deg_s) || std::fabs(deg_s) > config_.max_speed_deg_s) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "drive speed: %.1f deg/s refused: the limit is %.1f deg/s either way "
                    "(servo.max_speed_deg_s)",
                    deg_s, config_.max_speed_deg_s);
      return control_error(buf);
    }
  } else if (action != "enable" && action != "disable" && action != "reset") {
    return control_error("drive: unknown action \"" + action +
                         "\"; use status, enable, disable, reset or speed");
  }
  if (!config_.enabled) {
    return control_error("drive " + action + ": the servo link is off (servo.enabled is false)");
  }
  return command(action, deg_s);
}

nlohmann::json ServoLink::command(const std::string& action, double deg_s) {
  commands_.fetch_add(1);
  auto refuse = [&](const std::string& why) {
    command_failures_.fetch_add(1);
    return control_error("drive " + action + ": " + why);
  };
  // Bounded wait: the poller holds the mutex for at most one request with its retries.
  const auto bound =
      std::chrono::milliseconds((config_.retries + 1) * config_.timeout_ms * 2 + 500);
  // try_lock() in a short poll rather than try_lock_for(): the latter is pthread_mutex_clocklock,
  // which GCC 12's ThreadSanitizer does not intercept (it then reports every unlock as bogus).
  std::unique_lock lock(client_mutex_, std::defer_lock);
  const auto deadline = std::chrono::steady_clock::now() + bound;
  while (!lock.try_lock() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!lock.owns_lock()) {
    return refuse("the servo link is busy (no turn within " + std::to_string(bound.count()) +
                  " ms); try again");
  }
  if (!client_) {
    std::string e;
    {
      std::lock_guard info(info_mutex_);
      e = error_;
      // Disabling is safe to remember: it is applied the moment the link is back.
      if (action == "disable") want_enabled_ = false;
    }
    return refuse(
        "not connected to " + peer_ + (e.empty() ? "" : " (" + e + ")") +
        (action == "disable" ? "; the drive will be disabled when the link is back" : ""));
  }
  if (action == "enable") {
    std::lock_guard info(info_mutex_);
    if (last_ && last_->fault_code != 0) {
      command_failures_.fetch_add(1);
      return control_error("drive enable: the amplifier reports fault " +
                           std::to_string(last_->fault_code) + " (" +
                           mb::fault_name(last_->fault_code) +
                           "); clear its cause and run `yawscanctl drive reset` first");
    }
  }
  core::Expected<void> r;
  if (action == "enable") {
    r = client_->set_enabled(true);
  } else if (action == "disable") {
    r = client_->set_enabled(false);
  } else if (action == "reset") {
    r = client_->reset_fault();
  } else {
    r = client_->set_speed(deg_s);
  }
  if (!r) {
    if (r.error().code == ErrorCode::kTimeout) timeouts_.fetch_add(1);
    if (is_link_failure(r.error())) {
      note_error(r.error());
      link_failed_.store(true);
    }
    return refuse(r.error().message);
  }
  {
    std::lock_guard info(info_mutex_);
    if (action == "enable") want_enabled_ = true;
    if (action == "disable" || action == "reset") want_enabled_ = false;
    if (action == "speed") want_speed_deg_s_ = deg_s;
  }
  lock.unlock();
  if (action == "speed") {
    spdlog::info("servo: set point {:.1f} deg/s", deg_s);
  } else {
    spdlog::info("servo: {} requested", action);
  }
  {
    std::lock_guard wake(wake_mutex_);
    wake_flag_ = true;  // poll now, so status shows the effect soon
  }
  wake_.notify_all();
  nlohmann::json j = status();
  j["ok"] = true;
  return j;
}

}  // namespace yawscan::daemon
