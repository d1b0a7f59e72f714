// Simulation (see header).
#include "yawscan/sim/simulation.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "yawscan/sim/sim_clock.hpp"
#include "yawscan/sim/world/ground_truth_files.hpp"
#include "yawscan/sim/world/mesh.hpp"
#include "yawscan/sim/world/world_loader.hpp"

namespace yawscan::sim {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// The robot's scanner: the drive's axis 0.55 m above the floor under the base centre, 0.1 m
// ahead of it (tilted as configured); the LMS's optical centre 0.1 m above the drive flange, on
// the axis; its range bias.
core::ScannerMount robot_mount(const SimulationConfig& c) {
  core::ScannerMount m;
  m.pattern = c.pattern;
  m.drive_in_base = Eigen::Translation3d(0.1, 0.0, 0.55) *
                    Eigen::AngleAxisd(c.axis_roll_deg / kDeg, Eigen::Vector3d::UnitX()) *
                    Eigen::AngleAxisd(c.axis_pitch_deg / kDeg, Eigen::Vector3d::UnitY());
  m.lms_in_drive = Eigen::Vector3d(0.0, 0.0, 0.1);
  m.range_bias_m = c.range_bias_m;
  return m;
}

Eigen::Vector3d rpy(const Eigen::Matrix3d& r) {  // R = Rz(yaw) Ry(pitch) Rx(roll)
  return {std::atan2(r(2, 1), r(2, 2)), std::asin(std::clamp(-r(2, 0), -1.0, 1.0)),
          std::atan2(r(1, 0), r(0, 0))};
}

}  // namespace

core::Expected<std::unique_ptr<Simulation>> Simulation::open(SimulationConfig config) {
  std::unique_ptr<Simulation> s(new Simulation(std::move(config)));
  SimulationConfig& c = s->config_;
  auto world = world::load_named_world(c.world);
  if (!world) return tl::unexpected(world.error());
  s->world_ = std::move(*world);
  if (c.route_speed_m_s > 0) s->world_.route.speed_m_s = c.route_speed_m_s;
  if (c.route_turn_deg_s > 0) s->world_.route.turn_rad_s = c.route_turn_deg_s / kDeg;
  s->caster_ = std::make_unique<world::RayCaster>(s->world_);
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(c.out_dir) / "ground_truth", ec);
  if (ec) {
    return core::make_error(core::ErrorCode::kIo,
                            "cannot create " + c.out_dir + "/ground_truth: " + ec.message());
  }
  if (c.lms_link.empty()) c.lms_link = (std::filesystem::path(c.out_dir) / "lms291").string();

  SimRobotConfig r;
  r.bus = c.name;
  r.gpio_chip = c.name;
  r.seed = c.seed;
  r.servo.port = c.modbus_port;
  r.drive.seed = c.seed;
  r.base.seed = c.seed + 1;
  r.base.mode = c.scripted ? BaseMode::kScripted : BaseMode::kCommands;
  r.base.route = s->world_.route;
  if (c.route_delay_s > 0 && !r.base.route.waypoints.empty()) {
    // Standing at the start first: a waypoint where the robot already is, with a stop.
    world::RouteWaypoint wait;
    wait.xy = s->world_.start.head<2>();
    wait.stop_s = c.route_delay_s;
    r.base.route.waypoints.insert(r.base.route.waypoints.begin(), wait);
  }
  r.base.start = s->world_.start;
  const world::World* w = &s->world_;
  const world::RayCaster* caster = s->caster_.get();
  r.base.floor_z = [w](double x, double y) { return w->floor_z(Eigen::Vector2d(x, y)); };
  Simulation* self = s.get();
  r.base.sonar_range = [caster, self](const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                      double max_m, core::MonoTime t) -> std::optional<double> {
    const auto hit = caster->cast(o, d, max_m, core::to_seconds(t - self->epoch_));
    return hit ? std::optional<double>(hit->range_m) : std::nullopt;
  };
  auto robot = SimRobot::open(r);
  if (!robot) return tl::unexpected(robot.error());
  s->robot_ = std::move(*robot);

  BaseSim* base = &s->robot_->base();
  ScanDriveSim* drive = &s->robot_->drive();
  s->truth_.mount = robot_mount(c);
  // A beam just newer than the last 1 kHz tick takes the newest pose (at most 1 ms of motion).
  s->truth_.base_pose = [base](core::MonoTime t) -> std::optional<Eigen::Isometry3d> {
    const auto p = base->pose_at(t);
    return base_transform(p ? *p : base->pose());
  };
  s->truth_.drive_deg = [drive](core::MonoTime t) -> std::optional<double> {
    const auto a = drive->angle_at(t);
    return a ? a : std::optional<double>(drive->counters().angle_deg);
  };
  world::BeamModelConfig beam;
  s->scene_ =
      std::make_unique<WorldScene>(*s->caster_, world::BeamModel(beam, c.seed + 2), s->truth_);
  LmsDeviceConfig lms;
  auto pty = LmsPty::open(lms, *s->scene_, c.lms_link);
  if (!pty) return tl::unexpected(pty.error());
  s->lms_ = std::move(*pty);
  return s;
}

Simulation::~Simulation() { (void)stop(); }

void Simulation::start() {
  if (running_.exchange(true)) return;
  epoch_ = sim_now();
  truth_.epoch = epoch_;
  robot_->start();
  lms_->start();
  recorder_ = std::thread([this] { record(); });
}

void Simulation::record() {
  core::MonoTime last = epoch_;
  while (running_.load()) {
    sleep_until(sim_now() + std::chrono::milliseconds(50));
    for (const TimedBasePose& p : robot_->base().poses_since(last, std::chrono::milliseconds(10))) {
      last = p.time;
      const auto drive = robot_->drive().angle_at(p.time);
      if (!drive) continue;
      Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
      turn.linear() = Eigen::AngleAxisd(*drive / kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      Eigen::Isometry3d lms_in_drive = Eigen::Isometry3d::Identity();
      lms_in_drive.translation() = truth_.mount.lms_in_drive;
      const Eigen::Isometry3d lms =
          base_transform(p.pose) * truth_.mount.drive_in_base * turn * lms_in_drive;
      const Eigen::Vector3d a = rpy(lms.linear());
      char row[320];
      std::snprintf(row, sizeof row,
                    "%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n",
                    core::to_seconds(p.time - epoch_), core::to_seconds(p.time.time_since_epoch()),
                    lms.translation().x(), lms.translation().y(), lms.translation().z(), a.x(),
                    a.y(), a.z(), *drive, p.pose.x_m, p.pose.y_m, p.pose.z_m, p.pose.roll_rad,
                    p.pose.pitch_rad, p.pose.yaw_rad);
      std::lock_guard lock(trajectory_mutex_);
      trajectory_ += row;
      ++trajectory_rows_;
    }
  }
}

core::Expected<void> Simulation::stop() {
  if (running_.exchange(false)) {
    if (recorder_.joinable()) recorder_.join();
    lms_->stop();
    robot_->stop();
  }
  if (written_ || epoch_ == core::MonoTime{}) return {};
  written_ = true;
  return write_ground_truth();
}

core::Expected<void> Simulation::write_ground_truth() {
  const std::string dir = (std::filesystem::path(config_.out_dir) / "ground_truth").string();
  const double duration = core::to_seconds(sim_now() - epoch_);
  std::string trajectory =
      "t_s,mono_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,drive_deg,base_x_m,base_y_m,base_z_m,"
      "base_roll_rad,base_pitch_rad,base_yaw_rad\n";
  {
    std::lock_guard lock(trajectory_mutex_);
    trajectory += trajectory_;
  }
  const std::pair<const char*, std::string> files[] = {
      {"trajectory.csv", std::move(trajectory)},
      {"world_mesh.ply", world::world_mesh_ply(world_)},
      {"walls.json", world::walls_json(world_)},
      {"people.csv", world::people_csv(world_, duration, 10.0)},
      {"odometry_errors.csv", robot_->base().odometry_errors_csv()},
  };
  for (const auto& [name, text] : files) {
    if (auto ok = world::write_ground_truth_file(dir, name, text); !ok) return ok;
  }
  return {};
}

nlohmann::json Simulation::endpoints() const {
  return {
      {"world", world_.name},
      {"lms", lms_->path()},
      {"can_bus", config_.name},
      {"modbus", "127.0.0.1:" + std::to_string(robot_->servo().port())},
      {"gpio_chip", config_.name},
      {"ground_truth",
       std::filesystem::absolute(std::filesystem::path(config_.out_dir) / "ground_truth").string()},
      {"start",
       {{"x_m", world_.start.x()},
        {"y_m", world_.start.y()},
        {"yaw_deg", world_.start.z() * kDeg}}},
      {"pattern", config_.pattern == core::ScanPattern::kYawing ? "yawing" : "yawing_top"},
      {"mount",
       {{"drive_x_m", 0.1},
        {"drive_y_m", 0.0},
        {"drive_z_m", 0.55},
        {"axis_roll_deg", config_.axis_roll_deg},
        {"axis_pitch_deg", config_.axis_pitch_deg},
        {"lms_z_m", 0.1},
        {"range_bias_m", config_.range_bias_m}}},
      {"mode", config_.scripted ? "scripted" : "commands"}};
}

nlohmann::json Simulation::status() const {
  auto& robot = *robot_;
  const BasePose p = robot.base().pose();
  const auto b = robot.base().counters();
  const auto l = lms_->counters();
  const std::size_t waypoints = config_.scripted ? world_.route.waypoints.size() : 0;
  return {
      {"t_s", core::to_seconds(sim_now() - epoch_)},
      {"truth",
       {{"x_m", p.x_m},
        {"y_m", p.y_m},
        {"z_m", p.z_m},
        {"yaw_deg", p.yaw_rad * kDeg},
        {"roll_deg", p.roll_rad * kDeg},
        {"pitch_deg", p.pitch_rad * kDeg},
        {"v_m_s", p.v_m_s}}},
      {"drive_deg", robot.drive().counters().angle_deg},
      {"route",
       {{"waypoints", waypoints},
        {"reached", b.waypoints_reached},
        {"progress",
         waypoints ? std::min(1.0, static_cast<double>(b.waypoints_reached) /
                                       static_cast<double>(waypoints + (config_.route_delay_s > 0)))
                   : 0.0},
        {"done", b.route_done}}},
      {"lms", {{"scans_sent", l.scans_sent}, {"scans_dropped", l.scans_dropped}}},
      {"rays", scene_->rays()},
      {"base", {{"commands", b.commands}, {"estop", b.estop_latched}}}};
}

}  // namespace yawscan::sim
