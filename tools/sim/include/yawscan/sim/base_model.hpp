// The simulated robot base's physics and sensors, without transport or thread (BaseSim puts it on
// the CAN hub): skid-steer motion with limited accelerations, the 3D pose on the world's floor
// (tilting over steps), and the odometry error model of docs/worlds.md "Robot and odometry model"
// (wheel scale, turn slip, gyro bias/scale/noise/walk, bursts on steps), every error recorded.
#pragma once

#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "yawscan/core/time.hpp"
#include "yawscan/sim/route_follower.hpp"
#include "yawscan/sim/world/world.hpp"

namespace yawscan::sim {

// The floor height under a point (world::World::floor_z); empty: a flat floor at z = 0.
using FloorHeightFn = std::function<double(double x_m, double y_m)>;
// The range along a ray to the first surface within max_range_m (a RayCaster::cast), or none;
// empty: the walls of the rectangular room of BaseSimConfig. Called on the base's thread.
using SonarRangeFn = std::function<std::optional<double>(const Eigen::Vector3d& origin,
                                                         const Eigen::Vector3d& unit_direction,
                                                         double max_range_m, core::MonoTime time)>;

enum class BaseMode {
  kCommands,  // velocity commands from CAN, with the heartbeat timeout (autonomous mode)
  kScripted,  // follows BaseSimConfig::route itself; CAN commands are counted but ignored
};

// The odometry error model (docs/worlds.md "Robot and odometry model"). Zero everything for a
// perfect base; the gyro's bias and white noise are BaseSimConfig::gyro_bias_rad_s/_noise_rad_s.
struct OdometryErrorConfig {
  double left_scale = 0.005;    // the left wheels count (1 + this) x their travel
  double right_scale = -0.003;  // the right wheels count (1 + this) x their travel
  double slip_per_rad_s = 0.1;  // k: the wheels report (1 + k |omega|) x the body's turn
  double gyro_scale = 0.003;    // the gyro reports (1 + this) x the true yaw rate
  double gyro_bias_walk_rad_s_sqrt_s = 0.0;  // bias random walk density (0: constant bias)
  // Steps: while a wheel rides on a step's edge (it stands above the floor under its axle by more
  // than step_edge_m), per such crossing, each drawn with a factor uniform in [0.5, 1.5]:
  double step_edge_m = 0.005;
  double step_wheel_spin = 0.2;       // that side's wheels count this fraction of its speed extra
  double step_body_drag = 0.1;        // that side is held back by this fraction of its speed
  double step_gyro_rad_per_m = 0.15;  // the gyro reports +-this x the side's speed extra
  double log_period_s = 0.1;          // a "sample" row of the error record every this long
};

struct BaseSimConfig {
  std::uint32_t wheels_id = 0x201, gyro_id = 0x202, incline_id = 0x203, sonar_id = 0x204;
  std::uint32_t command_id = 0x101, estop_id = 0x080;
  double wheels_hz = 100.0, gyro_hz = 200.0, incline_hz = 20.0, sonar_hz = 10.0;
  double ticks_per_metre = 10000.0;
  double track_m = 0.6;         // skid-steer track, and the lateral spacing of the wheel contacts
  double wheelbase_m = 0.5;     // longitudinal spacing of the wheel contacts
  double wheel_radius_m = 0.2;  // wheels roll over step edges (the robot tilts while crossing)
  double command_timeout_s = 0.25;
  double max_accel_m_s2 = 1.0;
  double max_yaw_accel_rad_s2 = 3.0;
  double gyro_bias_rad_s = 0.002;   // the gyro's bias at start
  double gyro_noise_rad_s = 0.001;  // white noise, sigma of each gyro sample
  double incline_noise_rad = 0.0005;
  double room_half_x_m = 5.0;  // without sonar_range: a rectangular room centred on (0, 0)
  double room_half_y_m = 4.0;
  int sonars = 8;                   // evenly spaced around the base's rim, the first straight ahead
  double sonar_height_m = 0.3;      // above the base origin (the floor under its centre)
  double sonar_rim_m = 0.35;        // from the base centre
  double sonar_max_range_m = 10.0;  // farther: no echo
  double sonar_cone_rad = 0.13;     // half opening: five rays (centre, +-this across and up/down)
  std::uint32_t seed = 2;

  BaseMode mode = BaseMode::kCommands;
  world::Route route;  // kScripted: the route (world::World::route)
  RouteFollowerConfig follower;
  Eigen::Vector3d start{0, 0, 0};  // x, y, yaw at start (world::World::start)
  FloorHeightFn floor_z;
  SonarRangeFn sonar_range;
  OdometryErrorConfig odometry;
  double history_s = 10.0;  // the truth history pose_at() interpolates in (at the 1 kHz tick)
};

// The true pose of the base frame (x forward, y left, z up; origin on the floor plane under the
// base centre). Orientation R = Rz(yaw) Ry(pitch) Rx(roll): pitch > 0 is nose down, roll > 0 is
// the left side up. yaw_rad is not wrapped.
struct BasePose {
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
  double v_m_s = 0.0, omega_rad_s = 0.0;
  double left_m = 0.0, right_m = 0.0;  // distance each side travelled (truth)
  double z_m = 0.0, roll_rad = 0.0, pitch_rad = 0.0;
};

// world_from_base for a pose.
Eigen::Isometry3d base_transform(const BasePose& pose);

struct TimedBasePose {
  core::MonoTime time{};
  BasePose pose;
};

// One row of the odometry error record (odometry_errors.csv, docs/worlds.md).
struct OdometryErrorRecord {
  enum class Event : std::uint8_t { kSample, kStepOn, kStepOff };
  core::MonoTime time{};
  double t_s = 0.0;  // since the model started
  Event event = Event::kSample;
  int wheel = -1;  // step events: 0 front left, 1 front right, 2 rear left, 3 rear right
  double left_scale = 0.0, right_scale = 0.0;
  double slip = 0.0;  // k |omega| now
  double gyro_scale = 0.0, gyro_bias_rad_s = 0.0;
  double gyro_step_rad_s = 0.0;              // the step disturbance of the gyro now
  double left_spin = 0.0, right_spin = 0.0;  // extra wheel counts now, fraction of the side's speed
  double left_drag = 0.0, right_drag = 0.0;  // the side held back now, fraction of its speed
  double left_error_m = 0.0, right_error_m = 0.0;  // counted minus true travel, so far
  double gyro_error_rad = 0.0;  // integrated gyro minus true heading change, so far (with bias)
  double step_m = 0.0;          // step events: how far the wheel stands above the floor
};

// The CSV header line (with '\n') and one row per record.
std::string odometry_errors_csv(const std::vector<OdometryErrorRecord>& records);

// Sonar `i`'s range (none: no echo) from the rim of the base at `world_from_base` along its
// axis: the nearest of five rays over its cone (config.sonar_range, else the rectangular room).
std::optional<double> cast_sonar(const BaseSimConfig& config,
                                 const Eigen::Isometry3d& world_from_base, int i,
                                 core::MonoTime now);

class BaseModel {
 public:
  struct Odometry {
    double left_m = 0.0, right_m = 0.0;  // what the wheel encoders count (errors included)
    double gyro_bias_rad_s = 0.0;        // now
    double gyro_angle_rad = 0.0;         // the gyro's integrated reading (noise-free)
    std::uint64_t step_events = 0;       // wheel-on-edge crossings so far
    int wheels_on_edge = 0;
  };

  explicit BaseModel(const BaseSimConfig& config);

  // One tick of dt_s ending at `now`: the motors approach the target speeds within the
  // accelerations, the base moves over the floor, the sensors integrate.
  void step(core::MonoTime now, double dt_s, double v_target_m_s, double omega_target_rad_s);

  const BasePose& pose() const { return pose_; }
  Odometry odometry() const;
  // The gyro's mean rate since the previous read (or the start), with its white noise.
  double read_gyro(core::MonoTime now);
  // Pitch and roll with the inclinometer's noise.
  std::pair<double, double> read_incline();
  // Sonar `i`'s range (none: no echo) from the rim along its axis, at the current pose.
  std::optional<double> read_sonar(int i, core::MonoTime now) const;

  const std::vector<OdometryErrorRecord>& error_records() const { return records_; }
  double floor_at(double x_m, double y_m) const;

 private:
  struct Edge {  // one wheel's step crossing
    bool on = false;
    double spin = 0.0, drag = 0.0, gyro = 0.0;
  };
  // The height a wheel's contact stands at rolling over the floor along the heading (ux, uy),
  // and the floor's height right under its axle.
  std::pair<double, double> wheel_height(double x, double y, double ux, double uy) const;
  void update_terrain(core::MonoTime now, bool events);
  void record(core::MonoTime now, OdometryErrorRecord::Event event, int wheel, double step_m);

  BaseSimConfig config_;
  std::mt19937 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  BasePose pose_;
  double motor_v_ = 0.0, motor_omega_ = 0.0;
  double counts_left_ = 0.0, counts_right_ = 0.0;
  double gyro_bias_ = 0.0, gyro_angle_ = 0.0, true_angle_ = 0.0;
  double gyro_read_angle_ = 0.0;
  core::MonoTime gyro_read_time_{};
  bool gyro_read_once_ = false;
  std::array<Edge, 4> edges_{};
  std::array<double, 4> wheel_z_{};
  double terrain_x_ = 1e300, terrain_y_ = 0.0, terrain_yaw_ = 0.0;  // where wheel_z_ is from
  std::uint64_t step_events_ = 0;
  double elapsed_ = 0.0, log_due_ = 0.0;
  double slip_now_ = 0.0, gyro_step_now_ = 0.0;
  std::array<double, 2> spin_now_{}, drag_now_{};  // left, right
  std::vector<OdometryErrorRecord> records_;
};

}  // namespace yawscan::sim
