// Virtual 2D scans (see header).
#include "yawscan/core/map2d/virtual_scan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace yawscan::core::map2d {

namespace {

struct Candidate {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double range = -1.0;  // < 0: none yet
  double z = 0.0;       // height in the levelled robot frame
};

// Point i in the levelled robot frame.
Eigen::Vector3d robot_point(const Cloud& cloud, std::size_t i,
                            const Eigen::Isometry3d& world_to_robot) {
  return world_to_robot * Eigen::Vector3d(static_cast<double>(cloud.x[i]),
                                          static_cast<double>(cloud.y[i]),
                                          static_cast<double>(cloud.z[i]));
}

// A point of the levelled robot frame, projected: range < 0 when outside the band or window.
Candidate projected(const Eigen::Vector3d& r, const VirtualScanConfig& config) {
  if (!(r.z() >= config.min_z_m && r.z() <= config.max_z_m)) return {};
  const double range = std::hypot(r.x(), r.y());
  if (!(range >= config.min_range_m && range <= config.max_range_m)) return {};
  return {r.head<2>(), range, r.z()};
}

Candidate planar_point(const Cloud& cloud, std::size_t i, const Eigen::Isometry3d& world_to_robot,
                       const VirtualScanConfig& config) {
  return projected(robot_point(cloud, i, world_to_robot), config);
}

void push_point(Scan2& out, const Eigen::Vector2d& p, const VirtualScanConfig& config,
                bool object = false) {
  ScanPoint2 s;
  s.p = p;
  s.object = object;
  s.cov = point_covariance(p, config);
  s.bearing = std::atan2(p.y(), p.x());
  out.points.push_back(s);
}

// Consecutive points of a line (beam order) at the farthest surface's range: one surface, up or
// down the line. The surface the farthest point lies on is a run with a point in the band; its
// top is the run's highest point, at any height (a wall goes on above the band, up to the
// ceiling it meets; a window between gives no points and does not break the run). The ceiling
// also passes the surface's range, but beams hitting something else lie between.
// A run also knows whether the beam next to its lower end went farther: then the surface hangs
// over open space (a door's lintel, a table's edge), it does not stand on the floor.
struct SurfaceRun {
  double top = -std::numeric_limits<double>::infinity();
  double first_z = 0.0, last_z = 0.0;
  bool open = false, in_band = false;
  bool farther_before = false;  // the point before the run's first lies beyond the surface
  void extend(double z, bool in_band_point, bool previous_farther) {
    if (!open) {
      open = true;
      first_z = z;
      farther_before = previous_farther;
    }
    last_z = z;
    top = std::max(top, z);
    in_band = in_band || in_band_point;
  }
  // Ends the run at a point that lies beyond the surface or not (`farther_after`). `rising`:
  // the beams go up in order (1), down (-1), or unknown (0: the run's ends' heights decide).
  // The surface stands when any of its runs in the band does (a wall under an opening that
  // shows something beyond has a hanging run above the opening, but stands on the floor).
  void close(bool farther_after, int rising, double& surface_top, bool& seen, bool& stands) {
    if (open && in_band) {
      surface_top = std::max(surface_top, top);
      const bool lower_first = rising != 0 ? rising > 0 : first_z <= last_z;
      seen = true;
      stands = stands || !(lower_first ? farther_before : farther_after);
    }
    *this = SurfaceRun{};
  }
};

// The farthest point per (line, side): two sides for the yawing-top pattern (beams before and
// after the zenith), one for the yawing pattern. With a band, the points within `band` of the
// farthest are averaged instead: the maximum of the 20-100 noisy ranges a wall returns along a
// vertical line lies 1.5-2.5 sigma behind the surface, the mean of the band's points on it.
// With a minimum top, a line whose farthest surface (its run, above) ends lower while the line
// saw something beyond it (at any height: the ceiling, a wall behind) gives an `object` point:
// that surface is an object standing free (a machine, an oven). A wall below a window that
// reaches the ceiling ends low too, but nothing is seen beyond it. With overhangs dropped, a
// line whose farthest surface hangs over open space (none of its runs in the band has something
// nearer, or nothing, under it) gives no point.
void farthest_per_line(const Cloud& cloud, std::uint32_t first_line,
                       const Eigen::Isometry3d& world_to_robot, const VirtualScanConfig& config,
                       Scan2& out) {
  const bool two_sides = cloud.pattern == ScanPattern::kYawingTop;
  const double band = std::max(0.0, config.farthest_band_sigmas) * config.sigma_range_m;
  const bool check_top = config.farthest_min_top_m > config.min_z_m;
  const bool check_runs = check_top || config.farthest_drop_overhangs;
  // The runs follow a surface: at least 5 sigma, whatever the averaging band (the drive turns
  // while a line is taken, so an oblique wall's range drifts a few centimetres along the line).
  const double top_band = std::max(band, 5.0 * config.sigma_range_m);
  auto side_of = [&](std::size_t i) {
    return two_sides && static_cast<double>(cloud.phi_rad[i]) > std::numbers::pi / 2.0 ? 1 : 0;
  };
  std::size_t begin = 0;
  while (begin < cloud.size()) {
    std::size_t end = begin + 1;
    while (end < cloud.size() && cloud.line[end] == cloud.line[begin]) ++end;
    if (cloud.line[begin] < first_line) {
      begin = end;
      continue;
    }
    Candidate best[2];
    bool object[2] = {false, false};
    for (std::size_t i = begin; i < end; ++i) {
      const Candidate c = planar_point(cloud, i, world_to_robot, config);
      if (c.range >= 0.0 && c.range > best[side_of(i)].range) best[side_of(i)] = c;
    }
    bool overhang[2] = {false, false};
    if (band > 0.0 || check_runs) {
      Eigen::Vector2d sum[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
      int n[2] = {0, 0};
      double top[2] = {best[0].z, best[1].z};
      bool beyond[2] = {false, false};
      bool farther[2] = {false, false};  // the last point outside a run lay beyond the surface
      // Yawing-top: up to the zenith on side 0, down from it on side 1.
      const int rising[2] = {two_sides ? 1 : 0, two_sides ? -1 : 0};
      bool seen[2] = {false, false}, stands[2] = {false, false};
      SurfaceRun runs[2];
      for (std::size_t i = begin; i < end; ++i) {
        const int side = side_of(i);
        if (best[side].range < 0.0) continue;
        const Eigen::Vector3d r = robot_point(cloud, i, world_to_robot);
        const Candidate c = projected(r, config);
        if (check_runs) {
          const double h = std::hypot(r.x(), r.y());
          const bool far = h > best[side].range + top_band;
          beyond[side] = beyond[side] || far;
          if (r.z() >= config.min_z_m && std::abs(h - best[side].range) <= top_band) {
            runs[side].extend(r.z(), c.range >= 0.0, farther[side]);
          } else {
            runs[side].close(far, rising[side], top[side], seen[side], stands[side]);
            farther[side] = far;
          }
        }
        if (c.range < 0.0) continue;
        if (band <= 0.0 || c.range < best[side].range - band) continue;
        sum[side] += c.p;
        ++n[side];
      }
      for (int side = 0; side < 2; ++side) {
        runs[side].close(false, rising[side], top[side], seen[side], stands[side]);
        overhang[side] = config.farthest_drop_overhangs && seen[side] && !stands[side];
        if (n[side] > 0) best[side].p = sum[side] / static_cast<double>(n[side]);
        object[side] = check_top && beyond[side] && top[side] < config.farthest_min_top_m;
      }
    }
    for (int side = 0; side < 2; ++side) {
      if (best[side].range >= 0.0 && !overhang[side]) {
        push_point(out, best[side].p, config, object[side]);
      }
    }
    begin = end;
  }
}

void nearest_per_bearing(const Cloud& cloud, std::uint32_t first_line,
                         const Eigen::Isometry3d& world_to_robot, const VirtualScanConfig& config,
                         Scan2& out) {
  const double step = config.bearing_step_rad > 0.0 ? config.bearing_step_rad : 0.0174532925199;
  const auto bins = static_cast<std::size_t>(std::ceil(2.0 * std::numbers::pi / step));
  std::vector<Candidate> best(bins);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.line[i] < first_line) continue;
    const Candidate c = planar_point(cloud, i, world_to_robot, config);
    if (c.range < 0.0) continue;
    const double b = std::atan2(c.p.y(), c.p.x()) + std::numbers::pi;  // [0, 2 pi]
    const auto k = std::min(bins - 1, static_cast<std::size_t>(b / step));
    if (best[k].range < 0.0 || c.range < best[k].range) best[k] = c;
  }
  for (const Candidate& c : best) {
    if (c.range >= 0.0) push_point(out, c.p, config);
  }
}

}  // namespace

std::uint32_t first_steady_line(const Cloud& cloud, double max_tilt_change_rad) {
  if (!(max_tilt_change_rad > 0.0) || cloud.track.empty()) return 0;
  // The base's up axis in the world: constant on a plane, whatever the heading (the tilt seen
  // from the base would turn with it on a slope).
  auto up = [](const StampedPose& p) -> Eigen::Vector3d {
    return p.rotation * Eigen::Vector3d::UnitZ();
  };
  const Eigen::Vector3d ref = up(cloud.track.back());
  const double cos_bound = std::cos(max_tilt_change_rad);
  for (std::size_t l = cloud.track.size(); l-- > 0;) {
    if (up(cloud.track[l]).dot(ref) < cos_bound) {
      return static_cast<std::uint32_t>(l + 1);
    }
  }
  return 0;
}

VirtualScanConfig nearest_config(VirtualScanConfig base) {
  base.method = VirtualScanMethod::kNearest;
  base.max_z_m = std::min(base.max_z_m, 2.0);
  return base;
}

VirtualScanConfig slice_config(VirtualScanConfig base) {
  base.method = VirtualScanMethod::kNearest;
  base.min_z_m = 0.4;
  base.max_z_m = 0.6;
  return base;
}

Expected<VirtualScanConfig> virtual_scan_preset(std::string_view name, VirtualScanConfig base) {
  if (name == "farthest") {
    base.method = VirtualScanMethod::kFarthest;
    return base;
  }
  if (name == "nearest") return nearest_config(base);
  if (name == "slice") return slice_config(base);
  return make_error(ErrorCode::kParse, "unknown virtual scan '" + std::string(name) +
                                           "' (farthest, nearest or slice)");
}

Pose2 planar(const StampedPose& pose) {
  const Eigen::Vector3d ax = pose.rotation * Eigen::Vector3d::UnitX();
  return {pose.translation.x(), pose.translation.y(), std::atan2(ax.y(), ax.x())};
}

Eigen::Vector2d tilt(const StampedPose& pose) {
  return (pose.rotation.conjugate() * Eigen::Vector3d::UnitZ()).head<2>();
}

Eigen::Matrix2d point_covariance(const Eigen::Vector2d& p, const VirtualScanConfig& config) {
  const double range = p.norm();
  const Eigen::Vector2d u = range > 1e-9 ? Eigen::Vector2d(p / range) : Eigen::Vector2d::UnitX();
  const Eigen::Vector2d v(-u.y(), u.x());
  const double m2 = config.sigma_motion_m * config.sigma_motion_m;
  const double along = config.sigma_range_m * config.sigma_range_m + m2;
  const double across = range * range * config.sigma_bearing_rad * config.sigma_bearing_rad + m2;
  return along * u * u.transpose() + across * v * v.transpose();
}

void make_virtual_scan(const Cloud& cloud, const VirtualScanConfig& config, Scan2& out) {
  out.points.clear();
  out.index = cloud.index;
  const StampedPose& ref = cloud.track.empty() ? cloud.origin : cloud.track.back();
  out.time = ref.time;
  out.odometry = planar(ref);
  // The levelled robot frame at the reference: the base's position and heading, no roll or
  // pitch (the floor plane the 2D map lives in; heights are measured from the base's origin).
  Eigen::Isometry3d robot = Eigen::Isometry3d::Identity();
  robot.translation() = ref.translation;
  robot.linear() = Eigen::AngleAxisd(out.odometry.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Isometry3d world_to_robot = robot.inverse();
  const std::uint32_t first = first_steady_line(cloud, config.max_tilt_change_rad);
  if (config.method == VirtualScanMethod::kFarthest) {
    farthest_per_line(cloud, first, world_to_robot, config, out);
  } else {
    nearest_per_bearing(cloud, first, world_to_robot, config, out);
  }
  std::sort(out.points.begin(), out.points.end(),
            [](const ScanPoint2& a, const ScanPoint2& b) { return a.bearing < b.bearing; });
}

}  // namespace yawscan::core::map2d
