// BaseModel (see header).
#include "yawscan/sim/base_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace yawscan::sim {

namespace {

double approach(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}

// Horizontal distance from (x, y) along `angle` to the inside of the box |x| <= hx, |y| <= hy.
double range_to_box(double x, double y, double angle, double hx, double hy) {
  const double dx = std::cos(angle), dy = std::sin(angle);
  double t = 1e9;
  if (dx > 1e-9) t = std::min(t, (hx - x) / dx);
  if (dx < -1e-9) t = std::min(t, (-hx - x) / dx);
  if (dy > 1e-9) t = std::min(t, (hy - y) / dy);
  if (dy < -1e-9) t = std::min(t, (-hy - y) / dy);
  return std::max(t, 0.0);
}

// Wheel contacts in the base frame: front left, front right, rear left, rear right.
constexpr std::array<std::array<double, 2>, 4> kContactSign{{{1, 1}, {1, -1}, {-1, 1}, {-1, -1}}};
constexpr int kProfileHalf = 4;  // samples of the floor each side of an axle, over one radius

const char* event_name(OdometryErrorRecord::Event e) {
  switch (e) {
    case OdometryErrorRecord::Event::kSample:
      return "sample";
    case OdometryErrorRecord::Event::kStepOn:
      return "step_on";
    case OdometryErrorRecord::Event::kStepOff:
      return "step_off";
  }
  return "?";
}

}  // namespace

Eigen::Isometry3d base_transform(const BasePose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(p.x_m, p.y_m, p.z_m));
  t.rotate(Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(p.pitch_rad, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(p.roll_rad, Eigen::Vector3d::UnitX()));
  return t;
}

std::string odometry_errors_csv(const std::vector<OdometryErrorRecord>& records) {
  std::string out =
      "mono_ns,t_s,event,wheel,left_scale,right_scale,slip,gyro_scale,gyro_bias_rad_s,"
      "gyro_step_rad_s,left_spin,right_spin,left_drag,right_drag,left_error_m,right_error_m,"
      "gyro_error_rad,step_m\n";
  out.reserve(out.size() + records.size() * 160);
  char line[512];
  for (const OdometryErrorRecord& r : records) {
    const int n = std::snprintf(
        line, sizeof line,
        "%lld,%.4f,%s,%d,%.6f,%.6f,%.6f,%.6f,%.7f,%.6f,%.4f,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%.4f\n",
        static_cast<long long>(core::to_ns(r.time)), r.t_s, event_name(r.event), r.wheel,
        r.left_scale, r.right_scale, r.slip, r.gyro_scale, r.gyro_bias_rad_s, r.gyro_step_rad_s,
        r.left_spin, r.right_spin, r.left_drag, r.right_drag, r.left_error_m, r.right_error_m,
        r.gyro_error_rad, r.step_m);
    if (n > 0) out.append(line, std::min(static_cast<std::size_t>(n), sizeof line - 1));
  }
  return out;
}

BaseModel::BaseModel(const BaseSimConfig& config)
    : config_(config), rng_(config.seed), gyro_bias_(config.gyro_bias_rad_s) {
  pose_.x_m = config_.start.x();
  pose_.y_m = config_.start.y();
  pose_.yaw_rad = config_.start.z();
  update_terrain(core::MonoTime{}, false);
}

double BaseModel::floor_at(double x_m, double y_m) const {
  return config_.floor_z ? config_.floor_z(x_m, y_m) : 0.0;
}

std::pair<double, double> BaseModel::wheel_height(double x, double y, double ux, double uy) const {
  const double r = config_.wheel_radius_m;
  std::array<double, 2 * kProfileHalf + 1> z{};
  const auto offset = [&](int k) { return r * k / kProfileHalf; };
  for (int k = -kProfileHalf; k <= kProfileHalf; ++k) {
    const double o = offset(k);
    z[static_cast<std::size_t>(k + kProfileHalf)] = floor_at(x + o * ux, y + o * uy);
  }
  // The wheel rests on the highest point of the floor its circle meets: plain floor samples and
  // the corner of every step between two samples (found by bisection).
  double best = -1e300;
  for (int k = -kProfileHalf; k <= kProfileHalf; ++k) {
    const double o = offset(k);
    const double zk = z[static_cast<std::size_t>(k + kProfileHalf)];
    best = std::max(best, zk + std::sqrt(std::max(0.0, r * r - o * o)) - r);
    if (k == kProfileHalf) break;
    const double zn = z[static_cast<std::size_t>(k + kProfileHalf + 1)];
    if (std::abs(zn - zk) < 1e-4) continue;
    double lo = o, hi = offset(k + 1);
    for (int i = 0; i < 14; ++i) {
      const double mid = 0.5 * (lo + hi);
      const double zm = floor_at(x + mid * ux, y + mid * uy);
      (std::abs(zm - zk) < std::abs(zm - zn) ? lo : hi) = mid;
    }
    const double e = 0.5 * (lo + hi);
    best = std::max(best, std::max(zk, zn) + std::sqrt(std::max(0.0, r * r - e * e)) - r);
  }
  return {best, z[kProfileHalf]};
}

void BaseModel::update_terrain(core::MonoTime now, bool events) {
  const double moved = std::hypot(pose_.x_m - terrain_x_, pose_.y_m - terrain_y_);
  if (moved < 5e-5 && std::abs(pose_.yaw_rad - terrain_yaw_) < 1e-4) return;
  terrain_x_ = pose_.x_m;
  terrain_y_ = pose_.y_m;
  terrain_yaw_ = pose_.yaw_rad;
  const double c = std::cos(pose_.yaw_rad), s = std::sin(pose_.yaw_rad);
  const double hx = config_.wheelbase_m / 2.0, hy = config_.track_m / 2.0;
  std::uniform_real_distribution<double> factor(0.5, 1.5);
  for (std::size_t w = 0; w < 4; ++w) {
    const double ox = kContactSign[w][0] * hx, oy = kContactSign[w][1] * hy;
    const auto [height, under] =
        wheel_height(pose_.x_m + c * ox - s * oy, pose_.y_m + s * ox + c * oy, c, s);
    wheel_z_[w] = height;
    const double above = height - under;
    const bool on = above > config_.odometry.step_edge_m;
    Edge& e = edges_[w];
    if (on == e.on) continue;
    e.on = on;
    if (on) {
      const OdometryErrorConfig& m = config_.odometry;
      e.spin = m.step_wheel_spin * factor(rng_);
      e.drag = std::clamp(m.step_body_drag * factor(rng_), 0.0, 1.0);
      e.gyro = m.step_gyro_rad_per_m * factor(rng_) * ((rng_() & 1u) != 0 ? 1.0 : -1.0);
      if (events) ++step_events_;
    }
    if (events) {
      record(now, on ? OdometryErrorRecord::Event::kStepOn : OdometryErrorRecord::Event::kStepOff,
             static_cast<int>(w), above);
    }
  }
  // The base frame on the plane fitted to the four contacts.
  const double a = ((wheel_z_[0] + wheel_z_[1]) - (wheel_z_[2] + wheel_z_[3])) /
                   (2.0 * config_.wheelbase_m);  // rise per metre forward
  const double b = ((wheel_z_[0] + wheel_z_[2]) - (wheel_z_[1] + wheel_z_[3])) /
                   (2.0 * config_.track_m);  // rise per metre to the left
  pose_.z_m = 0.25 * (wheel_z_[0] + wheel_z_[1] + wheel_z_[2] + wheel_z_[3]);
  pose_.pitch_rad = -std::atan(a);
  pose_.roll_rad = std::asin(b / std::sqrt(1.0 + a * a + b * b));
}

void BaseModel::step(core::MonoTime now, double dt, double v_target, double omega_target) {
  motor_v_ = approach(motor_v_, v_target, config_.max_accel_m_s2 * dt);
  motor_omega_ = approach(motor_omega_, omega_target, config_.max_yaw_accel_rad_s2 * dt);
  const double half = config_.track_m / 2.0;
  const double vl = motor_v_ - motor_omega_ * half;
  const double vr = motor_v_ + motor_omega_ * half;

  // Step crossings: the crossing side is held back (truth), its wheels spin (counts), the gyro
  // is shaken. Wheels 0 and 2 are on the left, 1 and 3 on the right.
  spin_now_ = {0.0, 0.0};
  drag_now_ = {0.0, 0.0};
  gyro_step_now_ = 0.0;
  for (std::size_t w = 0; w < 4; ++w) {
    if (!edges_[w].on) continue;
    const std::size_t side = w % 2 == 0 ? 0 : 1;
    spin_now_[side] += edges_[w].spin;
    drag_now_[side] = std::max(drag_now_[side], edges_[w].drag);
    gyro_step_now_ += edges_[w].gyro * std::abs(side == 0 ? vl : vr);
  }
  const double bl = vl * (1.0 - drag_now_[0]);
  const double br = vr * (1.0 - drag_now_[1]);
  const double v_body = 0.5 * (bl + br);
  const double w_body = (br - bl) / config_.track_m;

  // Truth: horizontal motion at the mid-step heading, along the slope of the floor.
  const double ground = v_body * std::cos(pose_.pitch_rad);
  const double mid = pose_.yaw_rad + 0.5 * w_body * dt;
  pose_.x_m += ground * std::cos(mid) * dt;
  pose_.y_m += ground * std::sin(mid) * dt;
  pose_.yaw_rad += w_body * dt;
  pose_.v_m_s = v_body;
  pose_.omega_rad_s = w_body;
  pose_.left_m += bl * dt;
  pose_.right_m += br * dt;

  // Wheels: they turn at the motors' speed (plus the spin on an edge) and, skid steering,
  // report more turn than the body makes.
  const OdometryErrorConfig& m = config_.odometry;
  slip_now_ = m.slip_per_rad_s * std::abs(w_body);
  const double slip_turn = slip_now_ * w_body;
  counts_left_ += (1.0 + m.left_scale) * (vl * (1.0 + spin_now_[0]) - slip_turn * half) * dt;
  counts_right_ += (1.0 + m.right_scale) * (vr * (1.0 + spin_now_[1]) + slip_turn * half) * dt;

  // Gyro: scale, bias (walking), the step disturbance; white noise is added per sample.
  if (m.gyro_bias_walk_rad_s_sqrt_s > 0.0) {
    gyro_bias_ += m.gyro_bias_walk_rad_s_sqrt_s * std::sqrt(dt) * unit_(rng_);
  }
  gyro_angle_ += ((1.0 + m.gyro_scale) * w_body + gyro_bias_ + gyro_step_now_) * dt;
  true_angle_ += w_body * dt;

  update_terrain(now, true);
  elapsed_ += dt;
  if (elapsed_ >= log_due_) {
    log_due_ += std::max(m.log_period_s, 1e-3);
    record(now, OdometryErrorRecord::Event::kSample, -1, 0.0);
  }
}

void BaseModel::record(core::MonoTime now, OdometryErrorRecord::Event event, int wheel,
                       double step_m) {
  const OdometryErrorConfig& m = config_.odometry;
  OdometryErrorRecord r;
  r.time = now;
  r.t_s = elapsed_;
  r.event = event;
  r.wheel = wheel;
  r.left_scale = m.left_scale;
  r.right_scale = m.right_scale;
  r.slip = slip_now_;
  r.gyro_scale = m.gyro_scale;
  r.gyro_bias_rad_s = gyro_bias_;
  r.gyro_step_rad_s = gyro_step_now_;
  r.left_spin = spin_now_[0];
  r.right_spin = spin_now_[1];
  r.left_drag = drag_now_[0];
  r.right_drag = drag_now_[1];
  r.left_error_m = counts_left_ - pose_.left_m;
  r.right_error_m = counts_right_ - pose_.right_m;
  r.gyro_error_rad = gyro_angle_ - true_angle_;
  r.step_m = step_m;
  if (event != OdometryErrorRecord::Event::kSample && wheel >= 0) {
    // The drawn values of the crossing that starts (or the one that ends).
    const Edge& e = edges_[static_cast<std::size_t>(wheel)];
    (wheel % 2 == 0 ? r.left_spin : r.right_spin) = e.spin;
    (wheel % 2 == 0 ? r.left_drag : r.right_drag) = e.drag;
    r.gyro_step_rad_s = e.gyro;
  }
  records_.push_back(r);
}

BaseModel::Odometry BaseModel::odometry() const {
  Odometry o;
  o.left_m = counts_left_;
  o.right_m = counts_right_;
  o.gyro_bias_rad_s = gyro_bias_;
  o.gyro_angle_rad = gyro_angle_;
  o.step_events = step_events_;
  for (const Edge& e : edges_) o.wheels_on_edge += e.on ? 1 : 0;
  return o;
}

double BaseModel::read_gyro(core::MonoTime now) {
  const double noise = config_.gyro_noise_rad_s * unit_(rng_);
  double rate =
      (1.0 + config_.odometry.gyro_scale) * pose_.omega_rad_s + gyro_bias_ + gyro_step_now_;
  if (gyro_read_once_ && now > gyro_read_time_) {
    rate = (gyro_angle_ - gyro_read_angle_) / core::to_seconds(now - gyro_read_time_);
  }
  gyro_read_once_ = true;
  gyro_read_time_ = now;
  gyro_read_angle_ = gyro_angle_;
  return rate + noise;
}

std::pair<double, double> BaseModel::read_incline() {
  const double pitch = pose_.pitch_rad + config_.incline_noise_rad * unit_(rng_);
  const double roll = pose_.roll_rad + config_.incline_noise_rad * unit_(rng_);
  return {pitch, roll};
}

std::optional<double> BaseModel::read_sonar(int i, core::MonoTime now) const {
  return cast_sonar(config_, base_transform(pose_), i, now);
}

std::optional<double> cast_sonar(const BaseSimConfig& config, const Eigen::Isometry3d& t, int i,
                                 core::MonoTime now) {
  const double a = 2.0 * std::numbers::pi * i / std::max(config.sonars, 1);
  const Eigen::Vector3d origin =
      t * Eigen::Vector3d(config.sonar_rim_m * std::cos(a), config.sonar_rim_m * std::sin(a),
                          config.sonar_height_m);
  const double cone = config.sonar_cone_rad;
  const std::array<std::array<double, 2>, 5> rays{
      {{0, 0}, {cone, 0}, {-cone, 0}, {0, cone}, {0, -cone}}};  // across, up
  std::optional<double> best;
  for (const auto& [across, up] : rays) {
    const Eigen::Vector3d body(std::cos(up) * std::cos(a + across),
                               std::cos(up) * std::sin(a + across), std::sin(up));
    const Eigen::Vector3d dir = t.linear() * body;
    std::optional<double> r;
    if (config.sonar_range) {
      r = config.sonar_range(origin, dir, config.sonar_max_range_m, now);
    } else {
      const double horizontal = std::hypot(dir.x(), dir.y());
      if (horizontal > 1e-9) {
        const double d = range_to_box(origin.x(), origin.y(), std::atan2(dir.y(), dir.x()),
                                      config.room_half_x_m, config.room_half_y_m) /
                         horizontal;
        if (d <= config.sonar_max_range_m) r = d;
      }
    }
    if (r && (!best || *r < *best)) best = r;
  }
  return best;
}

}  // namespace yawscan::sim
