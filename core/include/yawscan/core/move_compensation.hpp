// Move compensation (paper 001 §II-A): every beam of an LMS line becomes a point in a
// world-fixed frame at its own time — the drive's angle then (AngleHistory), the base's pose
// then (PoseBuffer), the calibrated mount in between (ScannerMount: drive-axis position and
// tilt, LMS offset, range bias; the encoder zero is applied to the drive angle upstream).
//
// Speed: the exact transforms are computed at knots spaced `knot_spacing` over the line's time
// span and blended linearly per beam; between knots the drive turns at most 0.36 deg at its top
// speed (720 deg/s, 0.5 ms) and the base a fraction of that. Blending two turns d apart pulls a
// point r off the axis in by up to r d^2 / 8: 0.5 um at 10 m at 75 deg/s, 0.05 mm at the top
// speed. Fixed storage; project() allocates nothing.
#pragma once

#include <array>
#include <cstddef>
#include <span>

#include <Eigen/Core>

#include "yawscan/core/angle_history.hpp"
#include "yawscan/core/cloud.hpp"
#include "yawscan/core/pose_buffer.hpp"
#include "yawscan/core/scanner_geometry.hpp"

namespace yawscan::core {

struct MoveCompensationConfig {
  ScannerMount mount;
  Nanos knot_spacing{500'000};
  double min_range_m = 0.1;   // nearer returns (the robot itself, dust on the window) dropped
  double max_range_m = 80.0;  // farther ones too
};

// One decoded LMS line: per beam its range (NaN: no return), intensity and time; beam i lies at
// angle start_rad + i * step_rad in the fan.
struct LineBeams {
  std::span<const float> range_m;
  std::span<const float> intensity;
  std::span<const MonoTime> time;
  double start_rad = 0.0;
  double step_rad = 0.0;
};

enum class LineStatus {
  kOk,
  kEmpty,    // no beam with a range in [min, max]
  kNoDrive,  // the drive's angle is not known over the whole line
  kNoPose,   // the base's pose is not known over the whole line (see pose_status and pose_gap)
};

struct LineResult {
  LineStatus status = LineStatus::kEmpty;
  std::size_t points = 0;                              // written to `out`
  std::size_t out_of_range = 0;                        // beams with no return or outside [min, max]
  PoseLookup pose_status = PoseLookup::kInterpolated;  // the worst over the line's knots
  Nanos pose_gap{0};                                   // the largest gap seen
  MonoTime t_min{}, t_max{};                           // the line's beam time span
  double drive_mid_rad = 0.0;  // unwrapped drive angle at the middle of the span
  StampedPose first_pose;      // the base at t_min
  StampedPose mid_pose;        // the base at the middle of the span
};

class MoveCompensator {
 public:
  explicit MoveCompensator(MoveCompensationConfig config);

  // Projects the line's valid beams into `out` (it needs room for every beam).
  LineResult project(const LineBeams& line, const AngleHistory& drive, const PoseBuffer& poses,
                     std::span<CloudPoint> out);

  // The base's pose at `t`, blended from the last projected line's knots (t inside its span).
  StampedPose pose_at(MonoTime t) const;

  const MoveCompensationConfig& config() const { return config_; }

 private:
  static constexpr std::size_t kMaxKnots = 160;
  static constexpr std::size_t kMaxBeams = 1024;
  // The per-beam blend is plain arithmetic on these (Eigen's expressions are not inlined at -O2
  // and took half the time per beam). Each `*_step` is the change to the next knot.
  struct Knot {
    std::array<double, 12> world{};  // base pose * drive mount * turn * LMS offset, row-major 3x4
    std::array<double, 12> world_step{};
    double cos_turn = 1.0, sin_turn = 0.0;  // the drive's turn: sensor_from_lms = turn * LMS offset
    double cos_step = 0.0, sin_step = 0.0;
    double drive_rad = 0.0;  // unwrapped
    double drive_step = 0.0;
    StampedPose pose;  // the base's
  };
  void update_directions(const LineBeams& line);

  MoveCompensationConfig config_;
  std::array<Knot, kMaxKnots> knots_{};
  std::size_t knot_count_ = 0;
  MonoTime knot_t0_{};
  double knot_dt_ns_ = 1.0;
  // Beam directions in the LMS frame for the last (start, step, count).
  std::array<Eigen::Vector3d, kMaxBeams> dirs_{};
  double dirs_start_ = 0.0, dirs_step_ = 0.0;
  std::size_t dirs_count_ = 0;
};

}  // namespace yawscan::core
