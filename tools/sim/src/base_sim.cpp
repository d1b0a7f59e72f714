// BaseSim (see header).
#include "yawscan/sim/base_sim.hpp"

#include <algorithm>
#include <cmath>

#include "yawscan/drivers/can/base_frames.hpp"
#include "yawscan/sim/sim_clock.hpp"

namespace yawscan::sim {

namespace can = drivers::can;

namespace {

constexpr core::Nanos kTick = std::chrono::milliseconds(1);
constexpr int kMaxCatchUp = 100;  // ticks run late in a row before the rest is one long tick

BasePose lerp(const BasePose& a, const BasePose& b, double f) {
  const auto mix = [f](double x, double y) { return x + (y - x) * f; };
  BasePose p;
  p.x_m = mix(a.x_m, b.x_m);
  p.y_m = mix(a.y_m, b.y_m);
  p.yaw_rad = mix(a.yaw_rad, b.yaw_rad);  // unwrapped
  p.v_m_s = mix(a.v_m_s, b.v_m_s);
  p.omega_rad_s = mix(a.omega_rad_s, b.omega_rad_s);
  p.left_m = mix(a.left_m, b.left_m);
  p.right_m = mix(a.right_m, b.right_m);
  p.z_m = mix(a.z_m, b.z_m);
  p.roll_rad = mix(a.roll_rad, b.roll_rad);
  p.pitch_rad = mix(a.pitch_rad, b.pitch_rad);
  return p;
}

}  // namespace

BaseSim::BaseSim(BaseSimConfig config, CanHub& hub)
    : config_(std::move(config)), hub_(hub), model_(config_) {
  if (config_.mode == BaseMode::kScripted) {
    follower_ = std::make_unique<RouteFollower>(config_.route, config_.follower);
  }
  const double ticks = std::max(config_.history_s, 0.01) * 1000.0;
  history_.resize(static_cast<std::size_t>(std::ceil(ticks)) + 1);
  hub_.add_listener([this](const can::CanRx& rx) { on_frame(rx); });
}

BaseSim::~BaseSim() { stop(); }

void BaseSim::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void BaseSim::stop() {
  if (running_.exchange(false) && thread_.joinable()) thread_.join();
}

void BaseSim::on_frame(const can::CanRx& rx) {
  const std::uint32_t id = can::frame_id(rx.frame);
  std::lock_guard lock(mutex_);
  if (id == config_.command_id) {
    if (auto c = can::decode_velocity(rx.frame)) {
      ++counters_.commands;
      cmd_v_ = c->v_mm_s / 1000.0;
      cmd_omega_ = c->omega_mrad_s / 1000.0;
      cmd_drive_ = (c->flags & can::VelocityCommand::kDrive) != 0;
      last_command_ = rx.time;
      counters_.timed_out = false;
    }
  } else if (id == config_.estop_id) {
    if (auto e = can::decode_estop(rx.frame)) {
      if (e->engage && !counters_.estop_latched) ++counters_.estops;
      counters_.estop_latched = e->engage;
    }
  }
}

// A fixed 1 kHz tick on the monotonic clock; ticks missed while descheduled are run late (with
// their own times), so the model sees the same steps however the thread was scheduled.
void BaseSim::run() {
  core::MonoTime next = sim_now() + kTick;
  while (running_.load(std::memory_order_acquire)) {
    sleep_until(next);
    const core::MonoTime now = sim_now();
    int run = 0;
    while (next <= now && run < kMaxCatchUp) {
      tick(next, core::to_seconds(kTick));
      publish(next);
      next += kTick;
      if (++run > 1) {
        std::lock_guard lock(mutex_);
        ++counters_.late_ticks;
      }
    }
    if (next <= now) {  // far behind: the rest as one long tick
      tick(now, std::min(core::to_seconds(now - next + kTick), 0.1));
      publish(now);
      next = now + kTick;
    }
  }
}

void BaseSim::tick(core::MonoTime now, double dt) {
  std::lock_guard lock(mutex_);
  const bool fresh =
      !counters_.timed_out && core::to_seconds(now - last_command_) <= config_.command_timeout_s;
  if (!fresh && !counters_.timed_out) {
    counters_.timed_out = true;
    ++counters_.command_timeouts;
  }
  double v = 0.0, w = 0.0;
  if (follower_) {
    const BasePose& p = model_.pose();
    const RouteCommand c =
        follower_->update(now, RoutePose{p.x_m, p.y_m, p.yaw_rad, p.v_m_s, p.omega_rad_s});
    v = c.v_m_s;
    w = c.omega_rad_s;
    counters_.waypoints_reached = follower_->reached();
    counters_.route_done = follower_->done();
  } else if (fresh && cmd_drive_) {
    v = cmd_v_;
    w = cmd_omega_;
  }
  if (counters_.estop_latched) v = w = 0.0;
  model_.step(now, dt, v, w);
  ++counters_.ticks;
  elapsed_ += dt;

  history_[history_next_] = TimedBasePose{now, model_.pose()};
  if (++history_next_ == history_.size()) {
    history_next_ = 0;
    history_full_ = true;
  }
}

void BaseSim::publish(core::MonoTime now) {
  std::vector<can_frame> out;
  {
    std::lock_guard lock(mutex_);
    if (elapsed_ >= wheels_due_) {
      wheels_due_ += 1.0 / config_.wheels_hz;
      const BaseModel::Odometry o = model_.odometry();
      const auto count = [&](double m) {
        return static_cast<std::uint32_t>(
                   static_cast<std::int64_t>(std::llround(m * config_.ticks_per_metre))) &
               0xFFFFFF;
      };
      can::WheelsFrame f;
      f.left = count(o.left_m);
      f.right = count(o.right_m);
      f.seq = wheels_seq_++;
      const bool motors = follower_ ? true : !counters_.timed_out;
      f.flags = static_cast<std::uint8_t>(
          (counters_.estop_latched ? can::WheelsFrame::kEstop : 0) |
          (motors ? can::WheelsFrame::kMotorsOn : can::WheelsFrame::kCommandTimeout));
      out.push_back(can::encode(f, config_.wheels_id));
    }
    if (elapsed_ >= gyro_due_) {
      gyro_due_ += 1.0 / config_.gyro_hz;
      const double rate = model_.read_gyro(now);
      out.push_back(can::encode(can::GyroFrame{static_cast<std::int32_t>(std::lround(rate * 1e6)),
                                               gyro_seq_++, can::GyroFrame::kValid},
                                config_.gyro_id));
    }
    if (elapsed_ >= incline_due_) {
      incline_due_ += 1.0 / config_.incline_hz;
      const auto [pitch, roll] = model_.read_incline();
      const auto tenth_mrad = [](double rad) {
        return static_cast<std::int16_t>(std::clamp(std::lround(rad * 1e4), -32768L, 32767L));
      };
      out.push_back(can::encode(can::InclineFrame{tenth_mrad(pitch), tenth_mrad(roll),
                                                  incline_seq_++, can::InclineFrame::kValid},
                                config_.incline_id));
    }
    if (elapsed_ >= sonar_due_) {
      sonar_due_ += 1.0 / config_.sonar_hz;
      for (int first = 0; first < config_.sonars;
           first += static_cast<int>(can::SonarFrame::kPerFrame)) {
        can::SonarFrame s;
        s.first = static_cast<std::uint8_t>(first);
        for (std::size_t k = 0; k < can::SonarFrame::kPerFrame; ++k) {
          const int i = first + static_cast<int>(k);
          const std::optional<double> r =
              i < config_.sonars ? model_.read_sonar(i, now) : std::nullopt;
          s.ranges_mm[k] = r && *r < 65.0 ? static_cast<std::uint16_t>(std::lround(*r * 1000.0))
                                          : can::SonarFrame::kNoEcho;
        }
        s.seq = sonar_seq_++;
        out.push_back(can::encode(s, config_.sonar_id));
      }
    }
    counters_.frames += out.size();
  }
  for (const can_frame& f : out) hub_.send(f);
}

BasePose BaseSim::pose() const {
  std::lock_guard lock(mutex_);
  return model_.pose();
}

BaseSim::Counters BaseSim::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

std::optional<BasePose> BaseSim::pose_at(core::MonoTime t) const {
  std::lock_guard lock(mutex_);
  const std::size_t size = history_full_ ? history_.size() : history_next_;
  if (size == 0) return std::nullopt;
  const std::size_t start = history_full_ ? history_next_ : 0;
  const auto at = [&](std::size_t i) -> const TimedBasePose& {
    return history_[(start + i) % history_.size()];
  };
  if (t < at(0).time || t > at(size - 1).time) return std::nullopt;
  // The first entry at or after t.
  std::size_t lo = 0, hi = size - 1;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (at(mid).time < t) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  const TimedBasePose& b = at(lo);
  if (lo == 0 || b.time == t) return b.pose;
  const TimedBasePose& a = at(lo - 1);
  const double f = core::to_seconds(t - a.time) / core::to_seconds(b.time - a.time);
  return lerp(a.pose, b.pose, f);
}

std::vector<TimedBasePose> BaseSim::poses_since(core::MonoTime after, core::Nanos spacing) const {
  std::lock_guard lock(mutex_);
  std::vector<TimedBasePose> out;
  const std::size_t size = history_full_ ? history_.size() : history_next_;
  const std::size_t start = history_full_ ? history_next_ : 0;
  for (std::size_t i = 0; i < size; ++i) {
    const TimedBasePose& p = history_[(start + i) % history_.size()];
    if (p.time <= after) continue;
    if (!out.empty() && p.time - out.back().time < spacing) continue;
    out.push_back(p);
  }
  return out;
}

BaseModel::Odometry BaseSim::odometry() const {
  std::lock_guard lock(mutex_);
  return model_.odometry();
}

std::string BaseSim::odometry_errors_csv() const {
  std::lock_guard lock(mutex_);
  return sim::odometry_errors_csv(model_.error_records());
}

std::vector<OdometryErrorRecord> BaseSim::odometry_error_records() const {
  std::lock_guard lock(mutex_);
  return model_.error_records();
}

}  // namespace yawscan::sim
