// A 3D scan as the assembler makes it: structure of arrays, one entry per measured point, plus
// the scan's origin pose and the base's pose track (one pose per line) so that a cloud can be
// re-made without move compensation (the eval tool does). Storage is reserved once (reserve());
// push() then never allocates and refuses points beyond the capacity (they are counted).
//
// Frames: "world" is the odometry frame the daemon's dead reckoning integrates in (the world
// frame when base.initial_pose is set to the robot's start); "sensor" is the scanDrive frame of
// the 3D scanner (z: the turning axis, x: calibrated drive angle 0), fixed on the robot; the
// scanner mount (core/scanner_geometry.hpp) places it in the base frame.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "yawscan/core/scanner_geometry.hpp"
#include "yawscan/core/time.hpp"

namespace yawscan::core {

// A rigid pose at a time: the base frame in the world frame.
struct StampedPose {
  MonoTime time{};
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Isometry3d isometry() const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = rotation.toRotationMatrix();
    t.translation() = translation;
    return t;
  }
};

struct CloudPoint {
  Eigen::Vector3f world = Eigen::Vector3f::Zero();   // m, move-compensated
  Eigen::Vector3f sensor = Eigen::Vector3f::Zero();  // m, in the scanDrive frame
  float range_m = 0.0f;                              // bias-corrected range
  float theta_rad = 0.0f;                            // calibrated drive angle, in [0, 2 pi)
  float phi_rad = 0.0f;                              // beam angle in the fan, 0..pi
  float intensity = 0.0f;                            // reflectivity level / the mode's maximum
  MonoTime time{};                                   // when the beam was measured
  std::uint32_t line = 0;                            // line index in the scan
  std::uint16_t beam = 0;                            // value index in the line
};

class Cloud {
 public:
  // Per cloud.
  std::uint64_t index = 0;  // scan number since the daemon started (scanNNN)
  ScanPattern pattern = ScanPattern::kYawing;
  ScannerMount mount;              // the calibrated mount the points were made with
  StampedPose origin;              // the base's pose at the scan's first point
  std::vector<StampedPose> track;  // the base's pose at each line's middle beam, in line order
  MonoTime start{}, end{};         // first and last point's time
  std::uint64_t dropped = 0;       // points refused for lack of capacity

  // Per point (structure of arrays, all of size()).
  std::vector<float> x, y, z;     // world
  std::vector<float> sx, sy, sz;  // sensor
  std::vector<float> range_m, theta_rad, phi_rad, intensity;
  std::vector<std::int64_t> time_ns;
  std::vector<std::uint32_t> line;
  std::vector<std::uint16_t> beam;

  // Reserves storage for `points` points and `lines` track poses; clear() keeps it.
  void reserve(std::size_t points, std::size_t lines);
  // Empties points and the track, keeps the capacity; resets index, origin, start, end and
  // dropped (pattern and mount stay: whoever fills the cloud next sets them).
  void clear();
  std::size_t size() const { return x.size(); }
  std::size_t capacity() const { return capacity_; }
  bool empty() const { return x.empty(); }

  // Appends a point; false (and ++dropped) when the cloud is full. Never allocates after
  // reserve(); without reserve() it grows (readers and tests).
  bool push(const CloudPoint& p);
  bool push_track(const StampedPose& pose);
  CloudPoint point(std::size_t i) const;

 private:
  std::size_t capacity_ = 0;        // 0: unbounded (not reserved)
  std::size_t track_capacity_ = 0;  // 0: unbounded
};

}  // namespace yawscan::core
