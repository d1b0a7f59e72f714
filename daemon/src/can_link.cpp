// CanLink (see header).
#include "yawscan/daemon/can_link.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "yawscan/daemon/control_protocol.hpp"
#include "yawscan/daemon/rt/clock.hpp"
#include "yawscan/drivers/can/base_frames.hpp"
#include "yawscan/drivers/can/scan_drive_frames.hpp"

namespace yawscan::daemon {

namespace can = drivers::can;
using namespace std::chrono_literals;

void RateMeter::update(core::MonoTime t) {
  const std::int64_t ns = core::to_ns(t);
  last_ns_.store(ns, std::memory_order_relaxed);
  if (window_start_ns_ == 0) {
    window_start_ns_ = ns;
    return;
  }
  ++window_count_;
  if (ns - window_start_ns_ >= 1'000'000'000) {
    hz_.store(static_cast<double>(window_count_) * 1e9 / static_cast<double>(ns - window_start_ns_),
              std::memory_order_relaxed);
    window_start_ns_ = ns;
    window_count_ = 0;
  }
}

double RateMeter::hz(core::MonoTime now) const {
  const std::int64_t last = last_ns_.load(std::memory_order_relaxed);
  if (last == 0 || core::to_ns(now) - last > 2'000'000'000) return 0.0;
  return hz_.load(std::memory_order_relaxed);
}

namespace {

const char* state_name(int s) {
  switch (s) {
    case 0:
      return "closed";
    case 1:
      return "open";
    case 2:
      return "lost";
  }
  return "?";
}

constexpr std::array<const char*, 5> kKindNames{"drive", "wheels", "gyro", "incline", "sonar"};

}  // namespace

CanLink::CanLink(const config::CanConfig& can, const config::ScanDriveConfig& drive,
                 const config::BaseConfig& base)
    : can_(can),
      drive_(drive),
      base_(base),
      drive_ring_(static_cast<std::size_t>(can.ring_capacity)),
      wheel_ring_(static_cast<std::size_t>(can.ring_capacity)),
      gyro_ring_(static_cast<std::size_t>(can.ring_capacity)),
      incline_ring_(static_cast<std::size_t>(can.ring_capacity)),
      sonar_ring_(static_cast<std::size_t>(can.ring_capacity)) {}

CanLink::~CanLink() { stop(); }

void CanLink::start() {
  if (running_.exchange(true)) return;
  if (2 * base_.command_period_ms > base_.command_timeout_ms) {
    spdlog::warn(
        "can: base.command_period_ms ({}) is more than half the base's command timeout ({} ms): "
        "one late command stops the base",
        base_.command_period_ms, base_.command_timeout_ms);
  }
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "can_session");
    session();
  });
}

void CanLink::stop() {
  if (running_.exchange(false)) {
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  std::lock_guard lock(bus_mutex_);
  if (bus_) {
    cmd_v_ = 0.0;
    cmd_omega_ = 0.0;
    send_command();  // brake now rather than at the base's heartbeat timeout
  }
  close_bus();
}

void CanLink::set_error(const std::string& e) {
  std::lock_guard lock(info_mutex_);
  error_ = e;
}

bool CanLink::open_bus() {
  std::vector<can::CanFilter> filters;
  for (int id :
       {drive_.encoder_id, base_.wheels_id, base_.gyro_id, base_.incline_id, base_.sonar_id}) {
    filters.push_back({static_cast<std::uint32_t>(id), CAN_EFF_MASK});
  }
  auto bus = can_.backend == config::CanBackend::kSocketcan
                 ? can::open_socketcan(can_.interface, filters)
                 : can::open_user_can(can_.interface, filters);
  if (!bus) {
    set_error(bus.error().message);
    return false;
  }
  std::lock_guard lock(bus_mutex_);
  bus_ = std::move(*bus);
  {
    std::lock_guard info(info_mutex_);
    describe_ = bus_->describe();
    error_.clear();
  }
  last_frame_ns_.store(core::to_ns(mono_now()));
  generation_.fetch_add(1);
  rx_bus_.store(bus_.get(), std::memory_order_release);
  state_.store(kOpen);
  return true;
}

void CanLink::close_bus() {  // bus_mutex_ held
  rx_bus_.store(nullptr, std::memory_order_release);
  while (rx_busy_.load()) std::this_thread::yield();  // rx_step is out of the bus after this
  bus_.reset();
  state_.store(kClosed);
}

void CanLink::send_command() {  // bus_mutex_ held
  if (!bus_) return;
  const double v = cmd_v_.load(), w = cmd_omega_.load();
  can::VelocityCommand c;
  c.v_mm_s = static_cast<std::int16_t>(std::lround(v * 1000.0));
  c.omega_mrad_s = static_cast<std::int16_t>(std::lround(w * 1000.0));
  c.seq = command_seq_++;
  c.flags = (v != 0.0 || w != 0.0) ? can::VelocityCommand::kDrive : 0;
  if (bus_->send(can::encode(c, static_cast<std::uint32_t>(base_.command_id)))) {
    commands_sent_.fetch_add(1);
  } else {
    command_failures_.fetch_add(1);
  }
}

void CanLink::set_velocity(double v_m_s, double omega_rad_s) {
  cmd_v_ = std::clamp(v_m_s, -base_.max_speed_m_s, base_.max_speed_m_s);
  cmd_omega_ = std::clamp(omega_rad_s, -base_.max_turn_rad_s, base_.max_turn_rad_s);
}

core::Expected<void> CanLink::emergency_stop(bool engage) {
  if (engage) set_velocity(0.0, 0.0);
  std::lock_guard lock(bus_mutex_);
  if (!bus_) {
    return core::make_error(core::ErrorCode::kUnavailable,
                            "the CAN bus is not open (" + can_.interface + "); see status");
  }
  const can::EstopCommand e{engage, estop_seq_.fetch_add(1)};
  auto ok = bus_->send(can::encode(e, static_cast<std::uint32_t>(base_.estop_id)));
  if (ok && engage) estops_.fetch_add(1);
  return ok;
}

void CanLink::session() {
  bool opened_before = false;
  auto wait = [&](std::chrono::milliseconds d) {
    std::unique_lock lock(wake_mutex_);
    wake_.wait_for(lock, d, [&] { return !running_.load(); });
  };
  const auto period = std::chrono::milliseconds(base_.command_period_ms);
  while (running_.load()) {
    const int s = state_.load();
    if (s == kOpen) {
      {
        std::lock_guard lock(bus_mutex_);
        send_command();
      }
      wait(period);
      continue;
    }
    if (s == kLost) {
      std::lock_guard lock(bus_mutex_);
      close_bus();
      continue;
    }
    if (open_bus()) {
      if (opened_before) {
        reopens_.fetch_add(1);
        spdlog::warn("can: {} reopened", describe_);
      } else {
        spdlog::info("can: {} open", describe_);
      }
      opened_before = true;
    } else {
      wait(std::chrono::milliseconds(can_.reconnect_ms));
    }
  }
}

void CanLink::count_sequence(Kind kind, can::SequenceTracker& tracker, std::uint8_t seq,
                             std::uint32_t& lost_before) {
  const auto before = tracker.counts();
  lost_before = tracker.update(seq);
  const auto& after = tracker.counts();
  KindStats& k = kinds_[kind];
  k.lost.fetch_add(lost_before, std::memory_order_relaxed);
  k.repeated.fetch_add(after.repeated - before.repeated, std::memory_order_relaxed);
  k.restarts.fetch_add(after.restarts - before.restarts, std::memory_order_relaxed);
}

void CanLink::dispatch(const can::CanRx& rx) {
  const auto id = static_cast<int>(can::frame_id(rx.frame));
  auto accept = [&](Kind kind, bool decoded) {
    KindStats& k = kinds_[kind];
    if (!decoded) {
      k.malformed.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    k.frames.fetch_add(1, std::memory_order_relaxed);
    k.rate.update(rx.time);
    return true;
  };
  if (id == drive_.encoder_id) {
    const auto e = can::decode_encoder(rx.frame);
    if (!accept(kDrive, e.has_value())) return;
    DriveSample s;
    s.received = rx.time;
    s.drive_us = e->drive_us;
    s.status = e->status;
    const double turn =
        static_cast<double>(e->count) / drive_.ticks_per_rev + drive_.zero_offset_deg / 360.0;
    s.angle_rad = 2.0 * std::numbers::pi * (turn - std::floor(turn));
    // The drive says it has just booted: its sequence counter starts over (an 8-bit counter
    // alone cannot tell a restart from lost frames half the time).
    const bool booted = (e->status & can::EncoderFrame::kBooted) != 0;
    if (booted && !drive_booted_ && drive_seen_) {
      kinds_[kDrive].restarts.fetch_add(1, std::memory_order_relaxed);
      drive_seq_.reset();
    }
    drive_booted_ = booted;
    drive_seen_ = true;
    count_sequence(kDrive, drive_seq_, e->seq, s.lost_before);
    last_angle_rad_.store(s.angle_rad, std::memory_order_relaxed);
    drive_ring_.try_push(s);
  } else if (id == base_.wheels_id) {
    const auto w = can::decode_wheels(rx.frame);
    if (!accept(kWheels, w.has_value())) return;
    if (wheels_started_) {
      wheel_left_ticks_ += can::wrapped_delta(wheel_raw_left_, w->left, 24);
      wheel_right_ticks_ += can::wrapped_delta(wheel_raw_right_, w->right, 24);
    }
    wheels_started_ = true;
    wheel_raw_left_ = w->left;
    wheel_raw_right_ = w->right;
    WheelSample s;
    s.received = rx.time;
    s.left_m = static_cast<double>(wheel_left_ticks_) / base_.ticks_per_metre;
    s.right_m = static_cast<double>(wheel_right_ticks_) / base_.ticks_per_metre;
    s.flags = w->flags;
    count_sequence(kWheels, wheels_seq_, w->seq, s.lost_before);
    last_left_m_.store(s.left_m, std::memory_order_relaxed);
    last_right_m_.store(s.right_m, std::memory_order_relaxed);
    last_wheel_flags_.store(s.flags, std::memory_order_relaxed);
    wheel_ring_.try_push(s);
  } else if (id == base_.gyro_id) {
    const auto g = can::decode_gyro(rx.frame);
    if (!accept(kGyro, g.has_value())) return;
    GyroSample s;
    s.received = rx.time;
    s.yaw_rate_rad_s = g->yaw_rate_urad_s * 1e-6;
    s.valid = (g->status & can::GyroFrame::kValid) != 0;
    count_sequence(kGyro, gyro_seq_, g->seq, s.lost_before);
    last_yaw_rate_.store(s.yaw_rate_rad_s, std::memory_order_relaxed);
    gyro_ring_.try_push(s);
  } else if (id == base_.incline_id) {
    const auto i = can::decode_incline(rx.frame);
    if (!accept(kIncline, i.has_value())) return;
    InclineSample s;
    s.received = rx.time;
    s.pitch_rad = i->pitch_1e4_rad * 1e-4;
    s.roll_rad = i->roll_1e4_rad * 1e-4;
    s.valid = (i->status & can::InclineFrame::kValid) != 0;
    std::uint32_t lost = 0;
    count_sequence(kIncline, incline_seq_, i->seq, lost);
    incline_ring_.try_push(s);
  } else if (id == base_.sonar_id) {
    const auto f = can::decode_sonar(rx.frame);
    if (!accept(kSonar, f.has_value())) return;
    SonarSample s;
    s.received = rx.time;
    s.first = f->first;
    for (std::size_t k = 0; k < s.range_m.size(); ++k) {
      s.range_m[k] = f->ranges_mm[k] == can::SonarFrame::kNoEcho
                         ? std::numeric_limits<float>::quiet_NaN()
                         : static_cast<float>(f->ranges_mm[k]) * 1e-3f;
    }
    std::uint32_t lost = 0;
    count_sequence(kSonar, sonar_seq_, f->seq, lost);
    sonar_ring_.try_push(s);
  } else {
    unknown_ids_.fetch_add(1, std::memory_order_relaxed);
  }
}

void CanLink::rx_step(core::MonoTime now, RtLog& log) {
  if (rx_bus_.load(std::memory_order_acquire) == nullptr) return;
  rx_busy_.store(true);
  can::CanBus* bus = rx_bus_.load();
  if (bus == nullptr) {  // taken back between the two loads
    rx_busy_.store(false);
    return;
  }
  if (const auto g = generation_.load(std::memory_order_acquire); g != rx_generation_) {
    rx_generation_ = g;  // a new bus: the senders' counters start over for us
    for (auto* t : {&drive_seq_, &wheels_seq_, &gyro_seq_, &incline_seq_, &sonar_seq_}) t->reset();
    wheels_started_ = false;
    drive_seen_ = false;
  }
  bool any = false;
  for (int batch = 0; batch < 8; ++batch) {  // bounded: at most 512 frames per cycle
    const can::ReceiveResult r = bus->receive(rx_buf_);
    for (std::size_t i = 0; i < r.count; ++i) dispatch(rx_buf_[i]);
    any = any || r.count > 0;
    if (r.error != 0) {
      log.log(now, config::LogLevel::kError, "CAN bus lost (errno {}); reopening", r.error);
      state_.store(kLost);
      break;
    }
    if (r.count < rx_buf_.size()) break;
  }
  if (any) {
    last_frame_ns_.store(core::to_ns(now), std::memory_order_relaxed);
    if (silent_.exchange(false, std::memory_order_relaxed)) {
      log.log(now, config::LogLevel::kWarn, "CAN bus talking again");
    }
  } else if (!silent_.load(std::memory_order_relaxed) &&
             now - core::mono_from_ns(last_frame_ns_.load(std::memory_order_relaxed)) >
                 std::chrono::milliseconds(can_.silent_ms)) {
    silent_.store(true, std::memory_order_relaxed);
    silences_.fetch_add(1, std::memory_order_relaxed);
    log.log(now, config::LogLevel::kWarn, "CAN bus silent: no frame for {} ms", can_.silent_ms);
  }
  rx_busy_.store(false);
}

nlohmann::json CanLink::status() const {
  const core::MonoTime now = mono_now();
  nlohmann::json kinds = nlohmann::json::object();
  const std::array<int, kKinds> nominal{drive_.rate_hz, base_.wheels_rate_hz, base_.gyro_rate_hz, 0,
                                        0};
  for (std::size_t k = 0; k < kKinds; ++k) {
    const KindStats& s = kinds_[k];
    const auto frames = s.frames.load();
    kinds[kKindNames[k]] = {
        {"frames", frames},
        {"rate_hz", s.rate.hz(now)},
        {"nominal_hz", nominal[k] ? nlohmann::json(nominal[k]) : nlohmann::json(nullptr)},
        {"lost", s.lost.load()},
        {"repeated", s.repeated.load()},
        {"restarts", s.restarts.load()},
        {"malformed", s.malformed.load()},
        {"last_age_s", frames == 0 ? nlohmann::json(nullptr)
                                   : nlohmann::json(core::to_seconds(now - s.rate.last()))},
    };
  }
  const std::uint8_t flags = last_wheel_flags_.load();
  nlohmann::json j = {
      {"backend", can_.backend == config::CanBackend::kSocketcan ? "socketcan" : "user"},
      {"interface", can_.interface},
      {"state", state_name(state_.load())},
      {"silent", silent_.load()},
      {"silences", silences_.load()},
      {"reopens", reopens_.load()},
      {"unknown_ids", unknown_ids_.load()},
      {"frames", kinds},
      {"drive_angle_deg", last_angle_rad_.load() * 180.0 / std::numbers::pi},
      {"wheels_m", {last_left_m_.load(), last_right_m_.load()}},
      {"yaw_rate_rad_s", last_yaw_rate_.load()},
      {"base",
       {{"estop", (flags & can::WheelsFrame::kEstop) != 0},
        {"command_timeout", (flags & can::WheelsFrame::kCommandTimeout) != 0},
        {"command", {{"v_m_s", cmd_v_.load()}, {"omega_rad_s", cmd_omega_.load()}}},
        {"commands_sent", commands_sent_.load()},
        {"command_failures", command_failures_.load()},
        {"estops_sent", estops_.load()}}},
  };
  std::lock_guard lock(info_mutex_);
  j["bus"] = describe_;
  j["error"] = error_;
  return j;
}

nlohmann::json CanLink::handle(const nlohmann::json& request) {
  const std::string action = request.value("action", "status");
  if (action == "status") return {{"ok", true}, {"can", status()}};
  if (action == "velocity") {
    if (!request.contains("v_m_s") || !request.contains("omega_rad_s") ||
        !request["v_m_s"].is_number() || !request["omega_rad_s"].is_number()) {
      return control_error("base velocity needs numbers v_m_s and omega_rad_s");
    }
    set_velocity(request["v_m_s"].get<double>(), request["omega_rad_s"].get<double>());
    return {{"ok", true}, {"v_m_s", cmd_v_.load()}, {"omega_rad_s", cmd_omega_.load()}};
  }
  if (action == "stop") {
    set_velocity(0.0, 0.0);
    return {{"ok", true}};
  }
  if (action == "estop" || action == "release") {
    if (auto ok = emergency_stop(action == "estop"); !ok) return control_error(ok.error().message);
    return {{"ok", true}, {"estop", action == "estop"}};
  }
  return control_error("unknown base action '" + action +
                       "' (known: status, velocity, stop, estop, release)");
}

}  // namespace yawscan::daemon
