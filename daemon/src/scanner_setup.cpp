// Scanner set-up from the configuration (see header).
#include "yawscan/daemon/scanner_setup.hpp"

#include <numbers>

namespace yawscan::daemon {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

core::ScanPattern scan_pattern(config::ScanPatternName name) {
  return name == config::ScanPatternName::kYawingTop ? core::ScanPattern::kYawingTop
                                                     : core::ScanPattern::kYawing;
}

core::ScannerMount scanner_mount(const config::ScannerConfig& s) {
  core::ScannerMount m;
  m.pattern = scan_pattern(s.pattern);
  m.drive_in_base = Eigen::Translation3d(s.drive_x_m, s.drive_y_m, s.drive_z_m) *
                    Eigen::AngleAxisd(s.axis_roll_deg * kDeg, Eigen::Vector3d::UnitX()) *
                    Eigen::AngleAxisd(s.axis_pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(s.drive_yaw_deg * kDeg, Eigen::Vector3d::UnitZ());
  m.lms_in_drive = {s.lms_x_m, s.lms_y_m, s.lms_z_m};
  m.range_bias_m = s.range_bias_m;
  return m;
}

core::MoveCompensationConfig move_compensation_config(const config::ScannerConfig& s) {
  core::MoveCompensationConfig c;
  c.mount = scanner_mount(s);
  c.min_range_m = s.min_range_m;
  c.max_range_m = s.max_range_m;
  return c;
}

core::PoseBufferConfig pose_buffer_config(const config::ScannerConfig& s) {
  core::PoseBufferConfig c;
  c.max_extrapolation = std::chrono::milliseconds(s.max_extrapolation_ms);
  return c;
}

core::ScanBuilderConfig scan_builder_config(const config::YawscanConfig& config) {
  core::ScanBuilderConfig c;
  c.mount = scanner_mount(config.scanner);
  c.keep_partial = config.clouds.keep_partial;
  return c;
}

core::DeadReckoningConfig dead_reckoning_config(const config::BaseConfig& base) {
  core::DeadReckoningConfig c;
  c.track_m = base.track_m;
  c.initial = {base.initial_x_m, base.initial_y_m, base.initial_yaw_deg * kDeg};
  c.initial_z_m = base.initial_z_m;
  return c;
}

double lms_line_rate_hz(config::LmsVariant variant) {
  switch (variant) {
    case config::LmsVariant::k180x05:
    case config::LmsVariant::k100x05:
      return 75.0 / 2.0;
    case config::LmsVariant::k100x025:
      return 75.0 / 4.0;
    default:
      return 75.0;
  }
}

double scanning_speed_deg_s(const config::YawscanConfig& config) {
  if (!config.scanner.match_drive_speed) return config.servo.speed_deg_s;
  return config.scanner.drive_step_deg * lms_line_rate_hz(config.lms.variant);
}

}  // namespace yawscan::daemon
