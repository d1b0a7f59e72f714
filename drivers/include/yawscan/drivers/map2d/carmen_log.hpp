// CARMEN log files (the public 2D laser data sets: Intel lab, Freiburg 079, MIT CSAIL) as input
// for the 2D mapping path: FLASER, ROBOTLASER1 and ODOM lines parsed into typed records, and one
// laser record turned into a core::map2d::Scan2. Pure text codec plus a thin file reader (plain or
// gzip, told by the magic bytes). Bad lines are dropped and counted, never fatal.
//
// Beam angles follow CARMEN's own reader (global/laser_interface.c): an FLASER scan starts at
// -pi/2 and steps by carmen_laser_get_angle_increment(n): 1 deg for 180/181 beams, 0.5 deg for
// 360/361, 0.25 deg for 400/401, pi/(n-1) otherwise. So 180 beams cover -90..+89 deg (the SICK's
// 181st beam dropped) and 361 beams -90..+90 deg. docs/formats.md says how the shipped logs agree.
#pragma once

#include <cstddef>
#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "yawscan/core/error.hpp"
#include "yawscan/core/map2d/types.hpp"

namespace yawscan::drivers::map2d {

// A SICK LMS 2xx in cm mode reports 8183..8191 cm for "no return" (dazzle, out of range): an
// FLASER range at or above this is not a hit.
inline constexpr double kFlaserNoReturnM = 81.83;

// The largest text a log may inflate to (the biggest shipped log is 9.5 MB).
inline constexpr std::size_t kMaxCarmenLogBytes = std::size_t{1} << 30;

enum class CarmenLaserType { kFlaser, kRobotLaser1 };

// One laser message. Beam i points at start_angle_rad + i * angle_step_rad, counter-clockwise
// from the laser's x axis (forward).
struct CarmenLaser {
  CarmenLaserType type = CarmenLaserType::kFlaser;
  std::size_t line = 0;       // 1-based line in the log
  double time_s = 0.0;        // the message's timestamp (CARMEN's ipc timestamp), seconds
  std::vector<float> ranges;  // metres, as logged (no-return values included)
  double start_angle_rad = -std::numbers::pi / 2.0;
  double angle_step_rad = 0.0;
  double max_range_m = kFlaserNoReturnM;  // a range >= this is no return
  core::map2d::Pose2 laser_pose;          // the laser's pose in the log's world frame
  core::map2d::Pose2 odom_pose;           // the robot's pose by odometry (FLASER odom_x..)
};

// One ODOM message: the robot's pose and velocities.
struct CarmenOdom {
  std::size_t line = 0;
  double time_s = 0.0;
  core::map2d::Pose2 pose;
  double tv_m_s = 0.0;    // translational velocity
  double rv_rad_s = 0.0;  // rotational velocity
  double accel_m_s2 = 0.0;
};

// A parsed log. `lines` counts every line; each is a record, a comment (#), a PARAM, an unknown
// message (another type: NEFF, RAWLASER1, SYNC, ...) or a skipped line (malformed; the first
// such error is kept, "NAME:LINE: reason").
struct CarmenLog {
  std::vector<CarmenLaser> lasers;
  std::vector<CarmenOdom> odometry;
  std::size_t lines = 0;
  std::size_t comments = 0;
  std::size_t params = 0;
  std::size_t unknown_messages = 0;
  std::size_t skipped_lines = 0;
  std::string first_error;  // empty when skipped_lines == 0
};

// Parses CARMEN log text. Never fails on content: malformed lines (a bad number, a wrong count,
// a non-finite value) are skipped and counted. `name_for_errors` prefixes the error text.
core::Expected<CarmenLog> parse_carmen_log(std::string_view text,
                                           const std::string& name_for_errors);

// True when `bytes` start with the gzip magic (1f 8b).
bool is_gzip(std::string_view bytes);

// Inflates gzip data (all concatenated members; bytes after the last member that are not another
// member are ignored, as zlib's gzread does). kParse "NAME: ..." for corrupt or truncated data,
// or when the text would exceed max_bytes.
core::Expected<std::string> gunzip(std::string_view bytes, const std::string& name_for_errors,
                                   std::size_t max_bytes = kMaxCarmenLogBytes);

// Reads and parses a log file, plain or gzipped (told by the magic bytes, not the name). Errors
// name the path: kNotFound / kPermission / kIo from the file, kParse for bad gzip data.
core::Expected<CarmenLog> read_carmen_log(const std::string& path);

// How a laser record becomes a Scan2. The noise is a SICK LMS 2xx's in cm mode: +-15 mm typical
// range accuracy (the datasheet's systematic error, which dominates its 5 mm 1-sigma and the
// logs' 1 cm quantisation; the value core/map2d/virtual_scan.hpp uses for the LMS 291) and a
// quarter-degree bearing (beam spread and angle jitter).
struct CarmenScanConfig {
  double min_range_m = 0.1;  // closer readings are the scanner's window or dazzle
  double max_range_m =
      50.0;  // CARMEN's navigator_max_laser_range; the record's own limit applies too
  double sigma_range_m = 0.015;
  double sigma_bearing_rad = 0.25 * std::numbers::pi / 180.0;
};

// One laser record as a 2D scan in the laser's frame (the 2D path's robot frame): the beams with
// a return in [min_range_m, min(max_range_m, laser.max_range_m)), each with the covariance
// sigma_range^2 along the beam and (range * sigma_bearing)^2 across it, sorted by bearing.
// odometry = laser.laser_pose (for the corrected logs: the reference trajectory); time =
// laser.time_s in nanoseconds (saturated to the int64 range).
core::map2d::Scan2 to_scan2(const CarmenLaser& laser, const CarmenScanConfig& config = {},
                            std::uint64_t index = 0);

}  // namespace yawscan::drivers::map2d
