// The 2D mapping path's types (paper 001): planar poses, virtual 2D scans, extracted line
// segments and the SLAM's line map. Plain structs; the algorithms are in the neighbouring headers
// (virtual_scan, line_extraction, odometry_model, line_slam).
//
// Frames: "world" is the 2D odometry/map frame (x, y, yaw about z); "robot" is the base frame
// projected onto the floor plane at the scan's reference time.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include <Eigen/Core>

#include "yawscan/core/time.hpp"

namespace yawscan::core::map2d {

// An angle wrapped to (-pi, pi].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

// A planar rigid transform: the frame's origin and heading in its parent frame.
struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;

  Eigen::Vector2d t() const { return {x, y}; }
  Eigen::Matrix2d R() const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return (Eigen::Matrix2d() << c, -s, s, c).finished();
  }
  // This frame's point p expressed in the parent frame.
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const { return R() * p + t(); }
  // this ⊕ b: b (given in this frame) expressed in the parent frame.
  Pose2 operator*(const Pose2& b) const {
    const Eigen::Vector2d p = apply(b.t());
    return {p.x(), p.y(), wrap_angle(yaw + b.yaw)};
  }
  // ⊖this.
  Pose2 inverse() const {
    const Eigen::Vector2d p = -(R().transpose() * t());
    return {p.x(), p.y(), wrap_angle(-yaw)};
  }
};

// The robot's odometry pose at a time (the daemon's dead reckoning, projected to the plane).
struct StampedPose2 {
  MonoTime time{};
  Pose2 pose;
};

// One point of a 2D scan in the robot frame, with its 2x2 position covariance [m^2].
struct ScanPoint2 {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * 1e-4;
  double bearing = 0.0;  // atan2(p.y, p.x), the order points are kept in
  // The surface it lies on ends below the virtual scan's `farthest_min_top_m`: an object standing
  // free (a machine, a table), not a wall. Such points still make segments, and the SLAM uses
  // them as landmarks, but the published wall map leaves their features out.
  bool object = false;
};

// A (virtual) 2D scan: points in the robot frame at `time`, sorted by bearing in (-pi, pi];
// `odometry` is the robot's odometry pose at `time` (where the scan was taken, by odometry).
struct Scan2 {
  std::uint64_t index = 0;  // the 3D scan it came from (or the log's scan number)
  MonoTime time{};
  Pose2 odometry;
  std::vector<ScanPoint2> points;
};

// An extracted line segment in the scan's (robot) frame. The infinite line is the Hessian form
// x cos(alpha) + y sin(alpha) = r with r >= 0; cov is the 2x2 covariance of (alpha, r). The
// endpoints lie on the line (the first and last supporting points projected onto it), in scan
// order (bearing increasing).
struct LineSegment {
  double alpha = 0.0;
  double r = 0.0;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
  Eigen::Vector2d p0 = Eigen::Vector2d::Zero(), p1 = Eigen::Vector2d::Zero();
  int points = 0;         // supporting points
  int object_points = 0;  // of which ScanPoint2::object
  double length() const { return (p1 - p0).norm(); }
};

// A map feature in the SPmodel: a reference frame in the world whose x axis runs along the
// supporting line (origin at the segment's middle); the binding matrix B = [0 1 0; 0 0 1]
// keeps its y and yaw perturbations, whose covariance is `cov` (the SLAM's marginal). The
// endpoints are one-dimensional locations s0 < s1 on the frame's x axis.
struct MapFeature {
  std::uint32_t id = 0;
  Pose2 frame;
  double s0 = 0.0, s1 = 0.0;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();  // (d_y [m], d_yaw [rad]) in the frame
  int observations = 0;
  int object_observations = 0;  // by segments mostly of object points (LineSegment)
  Eigen::Vector2d end0() const { return frame.apply({s0, 0.0}); }
  Eigen::Vector2d end1() const { return frame.apply({s1, 0.0}); }
  double length() const { return s1 - s0; }
};

// The SLAM's robot estimate at one observation.
struct PathPose {
  std::uint64_t scan = 0;
  MonoTime time{};
  Pose2 estimate;                                 // the SLAM's pose
  Pose2 odometry;                                 // dead reckoning alone
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();  // (dx, dy, dyaw) in the robot frame
};

// What a mapping run made: the features, the path, and the run's counts.
struct LineMap {
  std::vector<MapFeature> features;
  std::vector<PathPose> path;
  std::uint64_t observations = 0;  // segments extracted, all scans
  std::uint64_t matched = 0;       // integrated into an existing feature
  std::uint64_t added = 0;         // became a new feature
  std::uint64_t rejected = 0;      // too short or too few points to add, or ambiguous
  std::uint64_t replaced = 0;      // features seen once, removed for a longer sighting
};

}  // namespace yawscan::core::map2d
