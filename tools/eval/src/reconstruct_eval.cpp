#include "yawscan/eval/reconstruct_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <numbers>
#include <sstream>

#include "yawscan/eval/surface_distance.hpp"

namespace yawscan::eval {

namespace {

double yaw_of(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

// Van der Corput in base b: a deterministic, evenly spread sequence in [0, 1).
double radical_inverse(unsigned i, unsigned b) {
  double f = 1.0, r = 0.0;
  for (; i > 0; i /= b) {
    f /= b;
    r += f * (i % b);
  }
  return r;
}

struct Sample {
  Eigen::Vector3d p;
  double area;
  Eigen::Vector3d normal;  // the triangle's, unit
  bool horizontal;         // the normal within ~18 deg of vertical
  std::uint32_t object;    // the triangle's object id (0: none)
};

std::vector<Sample> sample_mesh(const TruthMesh& mesh, double spacing) {
  std::vector<Sample> out;
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
    const Triangle& t = mesh.triangles[k];
    const std::uint32_t object = k < mesh.object.size() ? mesh.object[k] : 0u;
    const Eigen::Vector3d cross = (t.b - t.a).cross(t.c - t.a);
    const double area = 0.5 * cross.norm();
    if (area <= 0.0) continue;
    const Eigen::Vector3d normal = cross / cross.norm();
    const bool horizontal = std::abs(normal.z()) >= 0.95;
    const unsigned n = std::max(1u, unsigned(std::lround(area / (spacing * spacing))));
    for (unsigned i = 0; i < n; ++i) {
      const double r1 = std::sqrt((i + 0.5) / n), r2 = radical_inverse(i + 1, 2);
      out.push_back({(1 - r1) * t.a + r1 * (1 - r2) * t.b + r1 * r2 * t.c, area / n, normal,
                     horizontal, object});
    }
  }
  return out;
}

// The model's points hashed by a cube of `cell` edge: sorted keys, binary search.
class PointIndex {
 public:
  PointIndex(const std::vector<core::Cloud>& model, double cell) : cell_(cell) {
    for (std::size_t s = 0; s < model.size(); ++s)
      for (std::size_t i = 0; i < model[s].size(); ++i) {
        const Eigen::Vector3d p(double(model[s].x[i]), double(model[s].y[i]),
                                double(model[s].z[i]));
        if (p.allFinite()) entries_.push_back({key(p), int(s), p.cast<float>()});
      }
    std::sort(entries_.begin(), entries_.end(),
              [](const Entry& a, const Entry& b) { return a.key < b.key; });
  }
  // The scans with a point within `r` (<= cell) of p.
  void scans_near(const Eigen::Vector3d& p, double r, std::vector<int>& out) const {
    out.clear();
    const Eigen::Vector3i c = (p / cell_).array().floor().cast<int>();
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::uint64_t k = pack(c + Eigen::Vector3i(dx, dy, dz));
          auto lo = std::lower_bound(entries_.begin(), entries_.end(), k,
                                     [](const Entry& e, std::uint64_t v) { return e.key < v; });
          for (; lo != entries_.end() && lo->key == k; ++lo)
            if ((lo->p.cast<double>() - p).squaredNorm() <= r * r &&
                std::find(out.begin(), out.end(), lo->scan) == out.end())
              out.push_back(lo->scan);
        }
  }

 private:
  struct Entry {
    std::uint64_t key;
    int scan;
    Eigen::Vector3f p;
  };
  static std::uint64_t pack(const Eigen::Vector3i& c) {
    auto u = [](int v) { return std::uint64_t(std::uint32_t(v + (1 << 20)) & 0x1fffff); };
    return (u(c.x()) << 42) | (u(c.y()) << 21) | u(c.z());
  }
  std::uint64_t key(const Eigen::Vector3d& p) const {
    return pack((p / cell_).array().floor().cast<int>());
  }
  double cell_;
  std::vector<Entry> entries_;
};

// By the mesh's object id where it has one (world_mesh.ply: the kind in the top 8 bits, 4 floor,
// 6 ceiling; docs/worlds.md "Ground truth"), else by height.
SurfaceKind kind_of(const Sample& s, double floor_z, const ReconstructEvalConfig& config) {
  constexpr std::uint32_t kFloorObject = 4, kCeilingObject = 6;
  if (s.object != 0) {
    if (s.object >> 24 == kFloorObject) return SurfaceKind::kFloor;
    if (s.object >> 24 == kCeilingObject) return SurfaceKind::kCeiling;
    return SurfaceKind::kWallsAndObjects;
  }
  if (!s.horizontal) return SurfaceKind::kWallsAndObjects;
  if (s.p.z() <= floor_z + config.floor_band_m) return SurfaceKind::kFloor;
  if (s.p.z() >= floor_z + config.ceiling_above_m) return SurfaceKind::kCeiling;
  return SurfaceKind::kWallsAndObjects;
}

}  // namespace

const char* to_string(SurfaceKind k) {
  switch (k) {
    case SurfaceKind::kFloor:
      return "floor";
    case SurfaceKind::kCeiling:
      return "ceiling";
    default:
      return "walls_and_objects";
  }
}

ReconstructEval evaluate_reconstruction(const TruthMesh& mesh,
                                        const std::vector<Eigen::Isometry3d>& truth,
                                        const std::vector<Eigen::Isometry3d>& registered,
                                        const std::vector<core::Cloud>& model,
                                        const ReconstructEvalConfig& config) {
  ReconstructEval e;
  e.scans = int(model.size());
  const std::size_t n = std::min(truth.size(), registered.size());
  for (std::size_t i = 0; i < n; ++i) {
    ScanPoseError pe{
        int(i), (registered[i].translation() - truth[i].translation()).norm(),
        std::remainder(yaw_of(registered[i]) - yaw_of(truth[i]), 2 * std::numbers::pi) * 180.0 /
            std::numbers::pi};
    e.poses.push_back(pe);
    e.mean_translation_m += pe.translation_m / double(n);
    e.max_translation_m = std::max(e.max_translation_m, pe.translation_m);
    e.max_yaw_deg = std::max(e.max_yaw_deg, std::abs(pe.yaw_deg));
  }
  if (truth.empty() || mesh.triangles.empty()) return e;

  const SurfaceDistance surfaces(mesh.triangles);
  // Viewpoints: a grid at the scanner's height, clear of every surface by the robot's radius,
  // flood-filled from the first scan's position through lines of sight.
  Eigen::AlignedBox3d box;
  for (const Triangle& t : mesh.triangles) box.extend(t.a).extend(t.b).extend(t.c);
  const double h = config.scanner_height_m, step = config.view_spacing_m;
  const Eigen::Vector2d start = truth.front().translation().head<2>();
  const double z0 = truth.front().translation().z();
  const int nx = int(std::ceil((box.max().x() - box.min().x()) / step)) + 1,
            ny = int(std::ceil((box.max().y() - box.min().y()) / step)) + 1;
  const Eigen::Vector2d o(start.x() - std::ceil((start.x() - box.min().x()) / step) * step,
                          start.y() - std::ceil((start.y() - box.min().y()) / step) * step);
  auto at = [&](int x, int y) {
    return Eigen::Vector3d(o.x() + x * step, o.y() + y * step, z0 + h);
  };
  std::vector<std::uint8_t> state(std::size_t(nx + 1) * std::size_t(ny + 1), 0);  // 1 ok, 2 no
  auto index = [&](int x, int y) { return std::size_t(y) * std::size_t(nx + 1) + std::size_t(x); };
  auto clear = [&](const Eigen::Vector3d& p) {
    return surfaces.distance(p) >= config.robot_radius_m &&
           surfaces.distance(p - Eigen::Vector3d(0, 0, h - config.robot_radius_m - 0.05)) >=
               config.robot_radius_m;
  };
  std::vector<Eigen::Vector3d> views;
  std::deque<std::pair<int, int>> queue;
  const int sx = int(std::lround((start.x() - o.x()) / step)),
            sy = int(std::lround((start.y() - o.y()) / step));
  if (sx >= 0 && sy >= 0 && sx <= nx && sy <= ny) {
    state[index(sx, sy)] = 1;
    queue.push_back({sx, sy});
  }
  while (!queue.empty()) {
    const auto [x, y] = queue.front();
    queue.pop_front();
    views.push_back(at(x, y));
    const int nb[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
    for (const auto& v : nb) {
      if (v[0] < 0 || v[1] < 0 || v[0] > nx || v[1] > ny || state[index(v[0], v[1])]) continue;
      const Eigen::Vector3d p = at(v[0], v[1]);
      const bool ok = clear(p) && !surfaces.segment_hits(at(x, y), p, 0.0);
      state[index(v[0], v[1])] = ok ? 1 : 2;
      if (ok) queue.push_back({v[0], v[1]});
    }
  }
  e.viewpoints = views.size();

  std::vector<Eigen::Vector3d> scanners;
  for (const Eigen::Isometry3d& r : registered)
    scanners.push_back(r.translation() + Eigen::Vector3d(0, 0, h));
  const PointIndex points(model, config.within_m);
  const std::vector<Sample> samples = sample_mesh(mesh, config.sample_spacing_m);
  e.samples = samples.size();
  const double cos_min = std::cos(config.min_direction_deg * std::numbers::pi / 180.0);
  const double sin_incidence = std::sin(config.min_incidence_deg * std::numbers::pi / 180.0);
  std::vector<int> near;
  std::vector<double> first_scan(model.size(), 0.0);  // area first covered by scan k
  std::vector<std::size_t> order(views.size());
  for (const Sample& s : samples) {
    e.surface_area_m2 += s.area;
    // Visible: the viewpoints nearest first, the first clear line of sight.
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return (views[a] - s.p).squaredNorm() < (views[b] - s.p).squaredNorm();
    });
    bool visible = false;
    for (std::size_t i : order) {
      const Eigen::Vector3d sight = s.p - views[i];
      if (sight.norm() > config.max_range_m) break;
      if (std::abs(s.normal.dot(sight)) < sin_incidence * sight.norm()) continue;  // edge-on
      if (!surfaces.segment_hits(views[i], s.p, 0.02)) {
        visible = true;
        break;
      }
    }
    if (!visible) continue;
    ++e.visible_samples;
    e.visible_area_m2 += s.area;
    SurfaceCoverage& kind = e.by_kind[std::size_t(kind_of(s, z0, config))];
    kind.visible_m2 += s.area;
    points.scans_near(s.p, config.within_m, near);
    if (near.empty()) {
      if (config.keep_uncovered) e.uncovered.push_back(s.p);
      continue;
    }
    e.covered += s.area;
    kind.covered_m2 += s.area;
    first_scan[std::size_t(*std::min_element(near.begin(), near.end()))] += s.area;
    bool two = false;
    for (std::size_t a = 0; a < near.size() && !two; ++a)
      for (std::size_t b = a + 1; b < near.size() && !two; ++b) {
        if (std::size_t(near[a]) >= scanners.size() || std::size_t(near[b]) >= scanners.size())
          continue;
        const Eigen::Vector3d da = (s.p - scanners[std::size_t(near[a])]).normalized(),
                              db = (s.p - scanners[std::size_t(near[b])]).normalized();
        two = da.dot(db) <= cos_min;
      }
    if (two) {
      e.two_directions += s.area;
      kind.two_directions_m2 += s.area;
    }
  }
  double sum = 0.0;
  for (double a : first_scan) {
    sum += a;
    e.covered_after.push_back(e.visible_area_m2 > 0.0 ? sum / e.visible_area_m2 : 0.0);
  }
  if (e.visible_area_m2 > 0.0) {
    e.covered /= e.visible_area_m2;
    e.two_directions /= e.visible_area_m2;
  }
  return e;
}

core::Expected<std::vector<Eigen::Isometry3d>> parse_scan_poses_csv(std::string_view text,
                                                                    const std::string& name) {
  std::vector<Eigen::Isometry3d> out;
  std::istringstream in{std::string(text)};
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF files
    if (number == 1 || line.empty()) continue;
    int scan = 0;
    double t, x, y, z, roll, pitch, yaw;
    char tail = 0;
    if (std::sscanf(line.c_str(), "%d,%lf,%lf,%lf,%lf,%lf,%lf,%lf%c", &scan, &t, &x, &y, &z, &roll,
                    &pitch, &yaw, &tail) != 8 ||
        scan != int(out.size()))
      return core::make_error(core::ErrorCode::kParse,
                              name + ":" + std::to_string(number) +
                                  ": expected scan,t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad "
                                  "with scans numbered from 0");
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    p.translation() = Eigen::Vector3d(x, y, z);
    out.push_back(p);
  }
  return out;
}

}  // namespace yawscan::eval
