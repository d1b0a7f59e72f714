// A synthetic 3D scan for the 2D-mapping tests: a 10 x 8 x 3 m room with a table-high box in
// front of its east wall, scanned by an ideal yawing / yawing-top scanner 0.8 m above a base
// standing still (one line per degree of drive angle, one beam per degree in the fan).
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/scanner_geometry.hpp"

namespace yawscan::core::test {

constexpr double kPi = std::numbers::pi;

struct Box {
  Eigen::Vector3d lo, hi;
};

// Entry distance of a ray into a box from outside (slab method).
inline std::optional<double> enter(const Box& b, const Eigen::Vector3d& o,
                                   const Eigen::Vector3d& d) {
  double t0 = 0.0, t1 = 1e9;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (o[k] < b.lo[k] || o[k] > b.hi[k]) return std::nullopt;
      continue;
    }
    double a = (b.lo[k] - o[k]) / d[k], c = (b.hi[k] - o[k]) / d[k];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  if (t0 > t1 || t0 <= 1e-9) return std::nullopt;
  return t0;
}

// Exit distance of a ray from inside the room box.
inline double leave(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t = 1e9;
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 1e-12) t = std::min(t, (b.hi[k] - o[k]) / d[k]);
    if (d[k] < -1e-12) t = std::min(t, (b.lo[k] - o[k]) / d[k]);
  }
  return t;
}

inline const Box kRoom{{0, 0, 0}, {10, 8, 3}};
inline const Box kTable{{6, 2, 0}, {7, 5, 1.2}};  // in front of the east wall, table high

// What stands in the room, and an opening in its walls through which beams leave unanswered (a
// window: the slab of the wall it cuts).
struct Scene {
  std::vector<Box> boxes{kTable};
  std::optional<Box> window;
};

inline bool in_box(const Box& b, const Eigen::Vector3d& p) {
  return (p.array() >= b.lo.array() - 1e-9).all() && (p.array() <= b.hi.array() + 1e-9).all();
}

// A scan of the scene from a robot standing at (x, y) with heading yaw; the sensor 0.8 m above
// the base origin (the base origin on the floor). One line per degree of drive angle, one beam per
// degree in the fan.
inline Cloud scan_scene(const Scene& scene, ScanPattern pattern, double x, double y, double yaw,
                        std::uint64_t index = 7, std::int64_t time_ns = 1'000'000'000,
                        double range_sigma_m = 0.0, std::uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, range_sigma_m > 0.0 ? range_sigma_m : 1.0);
  Cloud c;
  c.pattern = pattern;
  c.index = index;
  StampedPose base;
  base.time = mono_from_ns(time_ns);
  base.translation = {x, y, 0.0};
  base.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d origin = base.translation + Eigen::Vector3d(0, 0, 0.8);
  const int lines = pattern == ScanPattern::kYawing ? 360 : 180;
  for (int l = 0; l < lines; ++l) {
    const double theta = l * kPi / 180.0;
    for (int b = 0; b <= 180; ++b) {
      const double phi = b * kPi / 180.0;
      const Eigen::Vector3d in_drive = beam_direction(pattern, phi);
      const Eigen::Vector3d d =
          base.rotation * (Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) * in_drive);
      double t = leave(kRoom, origin, d);
      bool box_hit = false;
      for (const Box& box : scene.boxes) {
        if (auto hit = enter(box, origin, d); hit && *hit < t) {
          t = *hit;
          box_hit = true;
        }
      }
      if (!box_hit && scene.window && in_box(*scene.window, origin + t * d)) continue;
      if (range_sigma_m > 0.0) t += noise(rng);  // the scanner's range noise, along the beam
      const Eigen::Vector3d w = origin + t * d;
      CloudPoint p;
      p.world = w.cast<float>();
      p.range_m = static_cast<float>(t);
      p.theta_rad = static_cast<float>(theta);
      p.phi_rad = static_cast<float>(phi);
      p.line = static_cast<std::uint32_t>(l);
      p.beam = static_cast<std::uint16_t>(b);
      c.push(p);
    }
    c.push_track(base);
  }
  return c;
}

// The room with its table.
inline Cloud scan_room(ScanPattern pattern, double x, double y, double yaw, std::uint64_t index = 7,
                       std::int64_t time_ns = 1'000'000'000, double range_sigma_m = 0.0,
                       std::uint32_t seed = 1) {
  return scan_scene(Scene{}, pattern, x, y, yaw, index, time_ns, range_sigma_m, seed);
}

// Distance of a world point to the nearest of the room's four walls.
inline double wall_distance(const Eigen::Vector2d& w) {
  return std::min(
      {std::abs(w.x()), std::abs(w.x() - 10.0), std::abs(w.y()), std::abs(w.y() - 8.0)});
}

inline bool on_table(const Eigen::Vector2d& w) {
  return w.x() > 5.99 && w.x() < 7.01 && w.y() > 1.99 && w.y() < 5.01;
}

}  // namespace yawscan::core::test
