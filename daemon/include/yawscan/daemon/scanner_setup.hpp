// The 3D scanner as the configuration describes it, in the core's terms: the calibrated mount
// (scanner section), the move compensation's and the scan builder's settings, the pose buffer's
// bounds, the servo speed that matches the LMS line rate, and the dead reckoning's start.
#pragma once

#include "yawscan/config/sections.hpp"
#include "yawscan/core/dead_reckoning.hpp"
#include "yawscan/core/move_compensation.hpp"
#include "yawscan/core/pose_buffer.hpp"
#include "yawscan/core/scan_builder.hpp"

namespace yawscan::daemon {

core::ScanPattern scan_pattern(config::ScanPatternName name);
core::ScannerMount scanner_mount(const config::ScannerConfig& scanner);
core::MoveCompensationConfig move_compensation_config(const config::ScannerConfig& scanner);
core::PoseBufferConfig pose_buffer_config(const config::ScannerConfig& scanner);
core::ScanBuilderConfig scan_builder_config(const config::YawscanConfig& config);
core::DeadReckoningConfig dead_reckoning_config(const config::BaseConfig& base);

// LMS lines per second: 75 Hz divided by the revolutions one line of the variant takes.
double lms_line_rate_hz(config::LmsVariant variant);
// The servo's set point: servo.speed_deg_s, or with scanner.match_drive_speed the drive step per
// line times the line rate (1 deg per 1 deg line -> 75 deg/s, a yawing scan in 4.8 s).
double scanning_speed_deg_s(const config::YawscanConfig& config);

}  // namespace yawscan::daemon
