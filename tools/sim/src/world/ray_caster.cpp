// The BVH ray caster: binned-SAH build over triangle and cylinder bounds, a stack traversal that
// visits the nearer child first, Moeller-Trumbore triangles and analytic capped cylinders.
#include "yawscan/sim/world/ray_caster.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace yawscan::sim::world {

namespace {

using Eigen::Vector3d;

constexpr double kTMin = 1e-9;     // a hit nearer than this is the surface the ray starts on
constexpr std::size_t kBins = 16;  // SAH bins per axis
constexpr std::size_t kMaxLeaf = 8;
constexpr double kTraversalCost = 1.0;  // relative to one primitive test
constexpr int kMedianDepth = 32;        // below this depth, median splits (stack bound)

double reflectivity_of(const World& w, int material) {
  if (material >= 0 && static_cast<std::size_t>(material) < w.materials.size()) {
    return w.materials[static_cast<std::size_t>(material)].reflectivity;
  }
  return w.materials.empty() ? 0.5 : w.materials.front().reflectivity;
}

// Moeller-Trumbore; the distance if the ray meets the triangle within (kTMin, t_max].
inline bool hit_triangle(const Vector3d& a, const Vector3d& e1, const Vector3d& e2,
                         const Vector3d& o, const Vector3d& d, double t_max, double& t_out) {
  const Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-15) return false;  // the ray runs in the triangle's plane
  const double inv = 1.0 / det;
  const Vector3d s = o - a;
  const double u = s.dot(p) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const Vector3d q = s.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = e2.dot(q) * inv;
  if (t <= kTMin || t > t_max) return false;
  t_out = t;
  return true;
}

// A capped cylinder; part 0 the side, 1 the cap at start, 2 the cap at the end.
inline bool hit_cylinder(const Vector3d& start, const Vector3d& axis, double length, double radius,
                         const Vector3d& o, const Vector3d& d, double t_max, double& t_out,
                         int& part) {
  const Vector3d w = o - start;
  const double wa = w.dot(axis);
  const double da = d.dot(axis);
  const Vector3d wp = w - wa * axis;
  const Vector3d dp = d - da * axis;
  const double a = dp.squaredNorm();
  double best = t_max;
  bool found = false;
  if (a > 1e-18) {
    const double b = wp.dot(dp);  // half of the usual b
    const double c = wp.squaredNorm() - radius * radius;
    const double disc = b * b - a * c;
    if (disc >= 0.0) {
      const double sq = std::sqrt(disc);
      const double q = -(b + std::copysign(sq, b));
      if (q != 0.0) {
        double t0 = q / a;
        double t1 = c / q;
        if (t0 > t1) std::swap(t0, t1);
        for (const double t : {t0, t1}) {
          if (t <= kTMin || t > best) continue;
          const double h = wa + t * da;
          if (h >= 0.0 && h <= length) {
            best = t;
            part = 0;
            found = true;
            break;
          }
        }
      }
    }
  }
  if (std::abs(da) > 1e-18) {
    for (int cap = 1; cap <= 2; ++cap) {
      const double h = cap == 1 ? 0.0 : length;
      const double t = (h - wa) / da;
      if (t <= kTMin || t > best) continue;
      const Vector3d r = wp + t * dp;  // the radial part of the hit point
      if (r.squaredNorm() <= radius * radius) {
        best = t;
        part = cap;
        found = true;
      }
    }
  }
  if (found) t_out = best;
  return found;
}

// Slab test of an axis-aligned box against [0, t_max]; inv_d has no zeros (see make_inverse).
inline bool hit_box(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                    const Vector3d& o, const Vector3d& inv_d, double t_max, double& t_near) {
  double t0 = 0.0;
  double t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    const auto i = static_cast<std::size_t>(k);
    double ta = (lo[i] - o[k]) * inv_d[k];
    double tb = (hi[i] - o[k]) * inv_d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = ta > t0 ? ta : t0;
    t1 = tb < t1 ? tb : t1;
  }
  t_near = t0;
  return t0 <= t1;
}

Vector3d make_inverse(const Vector3d& d) {
  Vector3d inv;
  for (int k = 0; k < 3; ++k) {
    const double c = d[k] == 0.0 ? std::copysign(1e-300, d[k]) : d[k];
    inv[k] = 1.0 / c;  // finite: (bound - origin) * inv is never 0 * inf
  }
  return inv;
}

double half_area(const std::array<double, 6>& b) {
  const double x = b[3] - b[0];
  const double y = b[4] - b[1];
  const double z = b[5] - b[2];
  return x * y + y * z + z * x;
}

std::array<double, 6> empty_box() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  return {inf, inf, inf, -inf, -inf, -inf};
}

void grow(std::array<double, 6>& b, const std::array<double, 6>& o) {
  for (std::size_t k = 0; k < 3; ++k) {
    b[k] = std::min(b[k], o[k]);
    b[k + 3] = std::max(b[k + 3], o[k + 3]);
  }
}

}  // namespace

struct RayCaster::Candidate {
  double t;
  int kind = -1;                    // 0 triangle, 1 static cylinder, 2 person
  std::uint32_t ref = 0xFFFFFFFFu;  // static primitives: equal distances go to the lower ref
  std::uint32_t index = 0;
  int part = 0;
  Cyl person{};  // the person's cylinder at the ray's time (kind 2)
};

RayCaster::RayCaster(const World& world) : world_(world) {
  for (const Triangle& t : tessellate(world_)) {
    const Vector3d e1 = t.b - t.a;
    const Vector3d e2 = t.c - t.a;
    triangles_.push_back(
        Tri{t.a, e1, e2, e1.cross(e2).normalized(), reflectivity_of(world_, t.material), t.object});
  }
  for (std::size_t i = 0; i < world_.cylinders.size(); ++i) {
    const Cylinder& c = world_.cylinders[i];
    if (!(c.radius_m > 0.0) || !(c.length_m > 0.0) || c.axis.norm() < 1e-12) continue;
    cylinders_.push_back(Cyl{c.start, c.axis.normalized(), c.length_m, c.radius_m,
                             reflectivity_of(world_, c.material),
                             object_id(ObjectKind::kCylinder, i)});
  }
  for (std::size_t i = 0; i < world_.people.size(); ++i) {
    const Person& p = world_.people[i];
    if (p.path.empty()) continue;
    Walker w{p.path.front(), p.path.front(), i, reflectivity_of(world_, p.material)};
    for (const Eigen::Vector2d& q : p.path) {
      w.lo = w.lo.cwiseMin(q);
      w.hi = w.hi.cwiseMax(q);
    }
    const Eigen::Vector2d r(p.radius_m + 1e-6, p.radius_m + 1e-6);
    w.lo -= r;
    w.hi += r;
    walkers_.push_back(w);
  }
  build();
}

void RayCaster::build() {
  const std::size_t n = triangles_.size() + cylinders_.size();
  std::vector<std::array<double, 6>> boxes(n);
  std::vector<Vector3d> centroids(n);
  for (std::size_t i = 0; i < triangles_.size(); ++i) {
    const Tri& t = triangles_[i];
    const Vector3d b = t.a + t.e1;
    const Vector3d c = t.a + t.e2;
    const Vector3d lo = t.a.cwiseMin(b).cwiseMin(c);
    const Vector3d hi = t.a.cwiseMax(b).cwiseMax(c);
    boxes[i] = {lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()};
  }
  for (std::size_t j = 0; j < cylinders_.size(); ++j) {
    const Cyl& c = cylinders_[j];
    const Vector3d end = c.start + c.axis * c.length_m;
    Vector3d ext;
    for (int k = 0; k < 3; ++k)
      ext[k] = c.radius_m * std::sqrt(std::max(0.0, 1 - c.axis[k] * c.axis[k]));
    ext.array() += 1e-9;
    const Vector3d lo = c.start.cwiseMin(end) - ext;
    const Vector3d hi = c.start.cwiseMax(end) + ext;
    boxes[triangles_.size() + j] = {lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()};
  }
  for (std::size_t i = 0; i < n; ++i) {
    centroids[i] = 0.5 * Vector3d(boxes[i][0] + boxes[i][3], boxes[i][1] + boxes[i][4],
                                  boxes[i][2] + boxes[i][5]);
  }
  refs_.resize(n);
  for (std::size_t i = 0; i < n; ++i) refs_[i] = static_cast<std::uint32_t>(i);
  nodes_.clear();
  nodes_.reserve(2 * n + 1);
  if (n > 0) build_node(refs_, 0, n, boxes, centroids, 0);
}

std::uint32_t RayCaster::build_node(std::vector<std::uint32_t>& refs, std::size_t begin,
                                    std::size_t end,
                                    const std::vector<std::array<double, 6>>& boxes,
                                    const std::vector<Vector3d>& centroids, int depth) {
  const auto me = static_cast<std::uint32_t>(nodes_.size());
  nodes_.push_back(Node{});
  std::array<double, 6> bounds = empty_box();
  std::array<double, 6> cbounds = empty_box();
  for (std::size_t i = begin; i < end; ++i) {
    grow(bounds, boxes[refs[i]]);
    const Vector3d& c = centroids[refs[i]];
    grow(cbounds, {c.x(), c.y(), c.z(), c.x(), c.y(), c.z()});
  }
  nodes_[me].lo = {bounds[0], bounds[1], bounds[2]};
  nodes_[me].hi = {bounds[3], bounds[4], bounds[5]};
  const std::size_t count = end - begin;
  const auto make_leaf = [&] {
    nodes_[me].first = static_cast<std::uint32_t>(begin);
    nodes_[me].count = static_cast<std::uint16_t>(count);
  };
  if (count <= 2) {
    make_leaf();
    return me;
  }

  if (depth >= kMedianDepth) {
    // Deep in an unbalanced tree: split at the median on the widest axis, which bounds the depth
    // (and the traversal stack) by kMedianDepth + log2(count).
    int axis = 0;
    for (int k = 1; k < 3; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const auto a = static_cast<std::size_t>(axis);
      if (cbounds[i + 3] - cbounds[i] > cbounds[a + 3] - cbounds[a]) axis = k;
    }
    const std::size_t mid = begin + count / 2;
    std::nth_element(
        refs.begin() + static_cast<std::ptrdiff_t>(begin),
        refs.begin() + static_cast<std::ptrdiff_t>(mid),
        refs.begin() + static_cast<std::ptrdiff_t>(end),
        [&](std::uint32_t x, std::uint32_t y) { return centroids[x][axis] < centroids[y][axis]; });
    nodes_[me].axis = static_cast<std::uint16_t>(axis);
    build_node(refs, begin, mid, boxes, centroids, depth + 1);
    nodes_[me].first = build_node(refs, mid, end, boxes, centroids, depth + 1);
    return me;
  }

  // Binned SAH: the cheapest of kBins - 1 planes on each axis.
  double best_cost = std::numeric_limits<double>::infinity();
  int best_axis = -1;
  std::size_t best_plane = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const auto ax = static_cast<std::size_t>(axis);
    const double lo = cbounds[ax];
    const double extent = cbounds[ax + 3] - lo;
    if (!(extent > 1e-12)) continue;
    std::array<std::array<double, 6>, kBins> bin_box;
    std::array<std::size_t, kBins> bin_count{};
    bin_box.fill(empty_box());
    for (std::size_t i = begin; i < end; ++i) {
      const double rel = (centroids[refs[i]][axis] - lo) / extent;
      const auto b =
          std::min(kBins - 1, static_cast<std::size_t>(rel * static_cast<double>(kBins)));
      ++bin_count[b];
      grow(bin_box[b], boxes[refs[i]]);
    }
    std::array<double, kBins> right_area{};
    std::array<std::size_t, kBins> right_count{};
    std::array<double, 6> acc = empty_box();
    std::size_t acc_n = 0;
    for (std::size_t b = kBins - 1; b > 0; --b) {
      grow(acc, bin_box[b]);
      acc_n += bin_count[b];
      right_area[b] = acc_n ? half_area(acc) : 0.0;
      right_count[b] = acc_n;
    }
    acc = empty_box();
    acc_n = 0;
    for (std::size_t plane = 1; plane < kBins; ++plane) {
      grow(acc, bin_box[plane - 1]);
      acc_n += bin_count[plane - 1];
      if (acc_n == 0 || right_count[plane] == 0) continue;
      const double cost = half_area(acc) * static_cast<double>(acc_n) +
                          right_area[plane] * static_cast<double>(right_count[plane]);
      if (cost < best_cost) {
        best_cost = cost;
        best_axis = axis;
        best_plane = plane;
      }
    }
  }
  const double leaf_cost = half_area(bounds) * static_cast<double>(count);
  const double split_cost = kTraversalCost * half_area(bounds) + best_cost;
  if (best_axis < 0 || (count <= kMaxLeaf && split_cost >= leaf_cost)) {
    if (best_axis < 0 && count > kMaxLeaf) {
      // Every centroid in one point: split the list in half so leaves stay small.
      const std::size_t mid = begin + count / 2;
      nodes_[me].axis = 0;
      build_node(refs, begin, mid, boxes, centroids, depth + 1);
      nodes_[me].first = build_node(refs, mid, end, boxes, centroids, depth + 1);
      return me;
    }
    make_leaf();
    return me;
  }
  const auto ax = static_cast<std::size_t>(best_axis);
  const double lo = cbounds[ax];
  const double extent = cbounds[ax + 3] - lo;
  const auto mid_it = std::partition(
      refs.begin() + static_cast<std::ptrdiff_t>(begin),
      refs.begin() + static_cast<std::ptrdiff_t>(end), [&](std::uint32_t r) {
        const double rel = (centroids[r][best_axis] - lo) / extent;
        return std::min(kBins - 1, static_cast<std::size_t>(rel * static_cast<double>(kBins))) <
               best_plane;
      });
  const auto mid = static_cast<std::size_t>(mid_it - refs.begin());
  nodes_[me].axis = static_cast<std::uint16_t>(best_axis);
  build_node(refs, begin, mid, boxes, centroids, depth + 1);
  nodes_[me].first = build_node(refs, mid, end, boxes, centroids, depth + 1);
  return me;
}

void RayCaster::test_primitive(std::uint32_t ref, const Vector3d& o, const Vector3d& d,
                               Candidate& best) const {
  double t = 0.0;
  if (ref < triangles_.size()) {
    const Tri& tri = triangles_[ref];
    if (hit_triangle(tri.a, tri.e1, tri.e2, o, d, best.t, t) && (t < best.t || ref < best.ref)) {
      best.t = t;
      best.ref = ref;
      best.kind = 0;
      best.index = ref;
    }
    return;
  }
  const std::uint32_t j = ref - static_cast<std::uint32_t>(triangles_.size());
  const Cyl& c = cylinders_[j];
  int part = 0;
  if (hit_cylinder(c.start, c.axis, c.length_m, c.radius_m, o, d, best.t, t, part) &&
      (t < best.t || ref < best.ref)) {
    best.t = t;
    best.ref = ref;
    best.kind = 1;
    best.index = j;
    best.part = part;
  }
}

void RayCaster::test_people(const Vector3d& o, const Vector3d& d, double time_s,
                            Candidate& best) const {
  for (const Walker& w : walkers_) {
    // The ray's footprint in x, y over [0, best.t] against the person's whole path: most rays
    // never come near a person.
    double t0 = 0.0;
    double t1 = best.t;
    bool miss = false;
    for (int k = 0; k < 2 && !miss; ++k) {
      if (d[k] == 0.0) {
        miss = o[k] < w.lo[k] || o[k] > w.hi[k];
        continue;
      }
      double ta = (w.lo[k] - o[k]) / d[k];
      double tb = (w.hi[k] - o[k]) / d[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      miss = t0 > t1;
    }
    if (miss) continue;
    const Person& p = world_.people[w.index];
    const Eigen::Vector2d xy = world_.person_at(w.index, time_s);
    // Closest approach in x, y first; the floor height only for rays that come near.
    const Eigen::Vector2d rel = xy - o.head<2>();
    const Eigen::Vector2d dxy = d.head<2>();
    const double dd = dxy.squaredNorm();
    const double along = dd > 0.0 ? std::max(0.0, rel.dot(dxy) / dd) : 0.0;
    if ((rel - along * dxy).squaredNorm() > p.radius_m * p.radius_m) continue;
    const Cyl c{Vector3d(xy.x(), xy.y(), world_.floor_z(xy)),
                Vector3d::UnitZ(),
                p.height_m,
                p.radius_m,
                w.reflectivity,
                object_id(ObjectKind::kPerson, w.index)};
    double t = 0.0;
    int part = 0;
    // A ray from inside the person (a sensor they walked into) is stopped where it starts.
    const double up = o.z() - c.start.z();
    const bool inside =
        (xy - o.head<2>()).squaredNorm() < p.radius_m * p.radius_m && up >= 0.0 && up <= p.height_m;
    if ((inside || hit_cylinder(c.start, c.axis, c.length_m, c.radius_m, o, d, best.t, t, part)) &&
        (t < best.t || best.kind < 0)) {
      best.t = t;
      best.kind = 2;
      best.index = static_cast<std::uint32_t>(w.index);
      best.part = part;
      best.person = c;
    }
  }
}

std::optional<RayHit> RayCaster::finish(const Vector3d& o, const Vector3d& d,
                                        const Candidate& best) const {
  if (best.kind < 0) return std::nullopt;
  RayHit hit;
  hit.range_m = best.t;
  hit.point = o + best.t * d;
  if (best.kind == 0) {
    const Tri& t = triangles_[best.index];
    hit.normal = t.normal;
    hit.reflectivity = t.reflectivity;
    hit.object = t.object;
  } else {
    const Cyl& c = best.kind == 1 ? cylinders_[best.index] : best.person;
    if (best.part == 0) {
      const Vector3d w = hit.point - c.start;
      hit.normal = (w - w.dot(c.axis) * c.axis).normalized();
    } else {
      hit.normal = best.part == 1 ? Vector3d(-c.axis) : c.axis;
    }
    hit.reflectivity = c.reflectivity;
    hit.object = c.object;
    hit.dynamic = best.kind == 2;
  }
  if (!hit.normal.allFinite()) hit.normal = -d;  // a ray from a person's axis
  if (hit.normal.dot(d) > 0.0) hit.normal = -hit.normal;
  return hit;
}

std::optional<RayHit> RayCaster::cast(const Vector3d& origin, const Vector3d& unit_direction,
                                      double max_range_m, double time_s) const {
  Candidate best{max_range_m};
  if (!nodes_.empty()) {
    const Vector3d inv = make_inverse(unit_direction);
    std::array<std::uint32_t, 64> stack;
    std::size_t sp = 0;
    std::uint32_t node = 0;
    double t_near = 0.0;
    if (hit_box(nodes_[0].lo, nodes_[0].hi, origin, inv, best.t, t_near)) {
      for (;;) {
        const Node& n = nodes_[node];
        if (n.count > 0) {
          for (std::uint32_t i = n.first; i < n.first + n.count; ++i) {
            test_primitive(refs_[i], origin, unit_direction, best);
          }
        } else {
          std::uint32_t left = node + 1;
          std::uint32_t right = n.first;
          double tl = 0.0;
          double tr = 0.0;
          const bool hl = hit_box(nodes_[left].lo, nodes_[left].hi, origin, inv, best.t, tl);
          const bool hr = hit_box(nodes_[right].lo, nodes_[right].hi, origin, inv, best.t, tr);
          if (hl && hr) {
            if (tr < tl) std::swap(left, right);
            stack[sp++] = right;  // at most the tree's depth, < 64 (kMedianDepth)
            node = left;
            continue;
          }
          if (hl || hr) {
            node = hl ? left : right;
            continue;
          }
        }
        // Pop, skipping nodes that lie beyond a hit found meanwhile.
        bool next = false;
        while (sp > 0) {
          node = stack[--sp];
          if (hit_box(nodes_[node].lo, nodes_[node].hi, origin, inv, best.t, t_near)) {
            next = true;
            break;
          }
        }
        if (!next) break;
      }
    }
  }
  test_people(origin, unit_direction, time_s, best);
  return finish(origin, unit_direction, best);
}

std::optional<RayHit> RayCaster::cast_brute_force(const Vector3d& origin,
                                                  const Vector3d& unit_direction,
                                                  double max_range_m, double time_s) const {
  Candidate best{max_range_m};
  const auto n = static_cast<std::uint32_t>(triangles_.size() + cylinders_.size());
  for (std::uint32_t r = 0; r < n; ++r) test_primitive(r, origin, unit_direction, best);
  test_people(origin, unit_direction, time_s, best);
  return finish(origin, unit_direction, best);
}

}  // namespace yawscan::sim::world
