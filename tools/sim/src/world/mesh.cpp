// Tessellation of the static world (walls with real holes, boxes, floors and their step faces, the
// ceiling, cylinders as prisms for export) and the ASCII PLY writer for world_mesh.ply.
#include "yawscan/sim/world/mesh.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <tuple>
#include <utility>

namespace yawscan::sim::world {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using Polygon = std::vector<Vector2d>;

constexpr double kEps = 1e-9;

struct Sink {
  std::vector<Triangle>& out;
  int material;
  std::uint32_t object;

  void tri(const Vector3d& a, const Vector3d& b, const Vector3d& c) const {
    if ((b - a).cross(c - a).squaredNorm() < 1e-24) return;  // degenerate: nothing to hit
    out.push_back(Triangle{a, b, c, material, object});
  }
  void quad(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d) const {
    tri(a, b, c);
    tri(a, c, d);
  }
};

// ---- walls ----------------------------------------------------------------------------------

struct Interval {
  double lo, hi;
};

// [lo, hi] minus every gap.
std::vector<Interval> subtract(Interval whole, const std::vector<Interval>& gaps) {
  std::vector<Interval> solid{whole};
  for (const Interval& g : gaps) {
    std::vector<Interval> next;
    for (const Interval& s : solid) {
      if (g.hi <= s.lo + kEps || g.lo >= s.hi - kEps) {
        next.push_back(s);
        continue;
      }
      if (g.lo > s.lo + kEps) next.push_back({s.lo, g.lo});
      if (g.hi < s.hi - kEps) next.push_back({g.hi, s.hi});
    }
    solid = std::move(next);
  }
  return solid;
}

bool covers(const std::vector<Interval>& set, double z) {
  return std::any_of(set.begin(), set.end(),
                     [z](const Interval& i) { return i.lo < z && z < i.hi; });
}

// The z ranges covered by exactly one of the two sets (where a vertical face is needed).
std::vector<Interval> symmetric_difference(const std::vector<Interval>& a,
                                           const std::vector<Interval>& b) {
  std::vector<double> cuts;
  for (const auto* set : {&a, &b}) {
    for (const Interval& i : *set) {
      cuts.push_back(i.lo);
      cuts.push_back(i.hi);
    }
  }
  std::sort(cuts.begin(), cuts.end());
  std::vector<Interval> out;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    if (cuts[k + 1] - cuts[k] < kEps) continue;
    const double mid = 0.5 * (cuts[k] + cuts[k + 1]);
    if (covers(a, mid) == covers(b, mid)) continue;
    if (!out.empty() && std::abs(out.back().hi - cuts[k]) < kEps) {
      out.back().hi = cuts[k + 1];
    } else {
      out.push_back({cuts[k], cuts[k + 1]});
    }
  }
  return out;
}

void tessellate_wall(const Wall& wall, std::size_t index, std::vector<Triangle>& out) {
  const auto& pts = wall.polyline;
  if (pts.size() < 2) return;
  const Sink sink{out, wall.material, object_id(ObjectKind::kWall, index)};
  const bool closed = pts.size() > 2 && (pts.front() - pts.back()).norm() < 1e-6;
  const std::size_t segments = pts.size() - 1;
  const double half_t = 0.5 * wall.thickness_m;
  const double base = wall.base_z_m;
  const double top = wall.base_z_m + wall.height_m;
  double s0 = 0.0;  // polyline length before this segment
  for (std::size_t k = 0; k < segments; ++k) {
    const Vector2d p0 = pts[k];
    const Vector2d p1 = pts[k + 1];
    const double length = (p1 - p0).norm();
    if (length < 1e-9) continue;
    const Vector2d d = (p1 - p0) / length;
    const Vector2d n(-d.y(), d.x());
    const bool joint_start = k > 0 || closed;
    const bool joint_end = k + 1 < segments || closed;
    const double u_start = joint_start ? -half_t : 0.0;
    const double u_end = length + (joint_end ? half_t : 0.0);

    // Openings in this segment's own coordinates u (metres from p0).
    struct Gap {
      double u0, u1;
      Interval z;
    };
    std::vector<Gap> gaps;
    std::vector<double> cuts{u_start, u_end};
    for (const Opening& o : wall.openings) {
      const double u0 = std::max(o.along_m - s0, 0.0);
      const double u1 = std::min(o.along_m + o.width_m - s0, length);
      if (u1 - u0 < kEps) continue;
      gaps.push_back({u0, u1, {base + o.sill_m, base + o.head_m}});
      cuts.push_back(u0);
      cuts.push_back(u1);
    }
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end(),
                           [](double a, double b) { return std::abs(a - b) < kEps; }),
               cuts.end());

    const auto at = [&](double u, double v, double z) {
      const Vector2d xy = p0 + d * u + n * v;
      return Vector3d(xy.x(), xy.y(), z);
    };
    std::vector<Interval> previous;  // solid z ranges of the column left of the current cut
    for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
      const double ua = cuts[c];
      const double ub = cuts[c + 1];
      const double um = 0.5 * (ua + ub);
      std::vector<Interval> holes;
      for (const Gap& g : gaps) {
        if (g.u0 < um && um < g.u1) holes.push_back(g.z);
      }
      const std::vector<Interval> solid = subtract({base, top}, holes);
      for (const Interval& s : solid) {
        sink.quad(at(ua, half_t, s.lo), at(ub, half_t, s.lo), at(ub, half_t, s.hi),
                  at(ua, half_t, s.hi));  // left face (normal +n)
        sink.quad(at(ub, -half_t, s.lo), at(ua, -half_t, s.lo), at(ua, -half_t, s.hi),
                  at(ub, -half_t, s.hi));  // right face
        sink.quad(at(ua, -half_t, s.hi), at(ua, half_t, s.hi), at(ub, half_t, s.hi),
                  at(ub, -half_t, s.hi));  // top (or a window's sill)
        sink.quad(at(ua, -half_t, s.lo), at(ub, -half_t, s.lo), at(ub, half_t, s.lo),
                  at(ua, half_t, s.lo));  // bottom (or an opening's head)
      }
      for (const Interval& f : symmetric_difference(previous, solid)) {
        sink.quad(at(ua, -half_t, f.lo), at(ua, half_t, f.lo), at(ua, half_t, f.hi),
                  at(ua, -half_t, f.hi));  // the wall's start, or a reveal of an opening
      }
      previous = solid;
    }
    for (const Interval& f : previous) {
      sink.quad(at(u_end, half_t, f.lo), at(u_end, -half_t, f.lo), at(u_end, -half_t, f.hi),
                at(u_end, half_t, f.hi));  // the wall's end
    }
    s0 += length;
  }
}

// ---- boxes ----------------------------------------------------------------------------------

void tessellate_box(const Box& box, std::size_t index, std::vector<Triangle>& out) {
  const Sink sink{out, box.material, object_id(ObjectKind::kBox, index)};
  const double c = std::cos(box.yaw_rad);
  const double s = std::sin(box.yaw_rad);
  std::array<Vector3d, 8> v;
  for (int i = 0; i < 8; ++i) {
    const double lx = ((i & 1) ? 0.5 : -0.5) * box.size.x();
    const double ly = ((i & 2) ? 0.5 : -0.5) * box.size.y();
    const double lz = (i & 4) ? box.size.z() : 0.0;
    v[static_cast<std::size_t>(i)] =
        box.base_center + Vector3d(c * lx - s * ly, s * lx + c * ly, lz);
  }
  constexpr std::array<std::array<std::size_t, 4>, 6> kFaces{{
      {0, 2, 3, 1},  // bottom
      {4, 5, 7, 6},  // top
      {0, 1, 5, 4},  // -y
      {2, 6, 7, 3},  // +y
      {0, 4, 6, 2},  // -x
      {1, 3, 7, 5},  // +x
  }};
  for (const auto& f : kFaces) sink.quad(v[f[0]], v[f[1]], v[f[2]], v[f[3]]);
}

// ---- cylinders as prisms (export only) ------------------------------------------------------

void tessellate_cylinder(const Cylinder& cyl, std::size_t index, int segments,
                         std::vector<Triangle>& out) {
  const Sink sink{out, cyl.material, object_id(ObjectKind::kCylinder, index)};
  const Vector3d axis = cyl.axis.normalized();
  const Vector3d helper = std::abs(axis.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX();
  const Vector3d e1 = axis.cross(helper).normalized();
  const Vector3d e2 = axis.cross(e1);
  const Vector3d end = cyl.start + axis * cyl.length_m;
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2.0 * std::numbers::pi * i / segments;
    const double a1 = 2.0 * std::numbers::pi * (i + 1) / segments;
    const Vector3d r0 = cyl.radius_m * (std::cos(a0) * e1 + std::sin(a0) * e2);
    const Vector3d r1 = cyl.radius_m * (std::cos(a1) * e1 + std::sin(a1) * e2);
    sink.quad(cyl.start + r0, cyl.start + r1, end + r1, end + r0);
    sink.tri(cyl.start, cyl.start + r1, cyl.start + r0);
    sink.tri(end, end + r0, end + r1);
  }
}

// ---- floors ---------------------------------------------------------------------------------

double cross2(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double signed_area(const Polygon& p) {
  double a = 0.0;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) a += cross2(p[j], p[i]);
  return 0.5 * a;
}

Polygon without_closing_point(Polygon p) {
  if (p.size() > 3 && (p.front() - p.back()).norm() < 1e-9) p.pop_back();
  return p;
}

bool in_triangle(const Vector2d& p, const Vector2d& a, const Vector2d& b, const Vector2d& c) {
  return cross2(b - a, p - a) >= -1e-12 && cross2(c - b, p - b) >= -1e-12 &&
         cross2(a - c, p - c) >= -1e-12;
}

// Ear clipping of a simple polygon (either orientation) into counter-clockwise triangles.
std::vector<std::array<Vector2d, 3>> triangulate(Polygon poly) {
  std::vector<std::array<Vector2d, 3>> out;
  poly = without_closing_point(std::move(poly));
  if (poly.size() < 3) return out;
  if (signed_area(poly) < 0.0) std::reverse(poly.begin(), poly.end());
  std::vector<std::size_t> idx(poly.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::size_t guard = 0;
  while (idx.size() > 3 && guard < 10 * poly.size() * poly.size()) {
    ++guard;
    bool clipped = false;
    for (std::size_t i = 0; i < idx.size(); ++i) {
      const std::size_t ip = idx[(i + idx.size() - 1) % idx.size()];
      const std::size_t ic = idx[i];
      const std::size_t in = idx[(i + 1) % idx.size()];
      const Vector2d& a = poly[ip];
      const Vector2d& b = poly[ic];
      const Vector2d& c = poly[in];
      const double turn = cross2(b - a, c - b);
      if (turn < 1e-14) {
        if (std::abs(turn) < 1e-14) {  // collinear: drop the middle point
          idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(i));
          clipped = true;
          break;
        }
        continue;  // reflex
      }
      bool empty = true;
      for (const std::size_t j : idx) {
        if (j == ip || j == ic || j == in) continue;
        if (in_triangle(poly[j], a, b, c)) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      out.push_back({a, b, c});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
      break;
    }
    if (!clipped) break;  // not simple: keep what was cut so far
  }
  if (idx.size() == 3) out.push_back({poly[idx[0]], poly[idx[1]], poly[idx[2]]});
  return out;
}

// The part of convex `poly` left of the directed line a->b (Sutherland-Hodgman, one edge).
Polygon clip_left(const Polygon& poly, const Vector2d& a, const Vector2d& b) {
  Polygon out;
  const Vector2d e = b - a;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vector2d& p = poly[i];
    const Vector2d& q = poly[(i + 1) % poly.size()];
    const double sp = cross2(e, p - a);
    const double sq = cross2(e, q - a);
    if (sp >= 0.0) out.push_back(p);
    if ((sp >= 0.0) != (sq >= 0.0)) out.push_back(p + (q - p) * (sp / (sp - sq)));
  }
  return out;
}

// Convex `poly` minus the convex counter-clockwise triangle `t`: disjoint convex pieces.
std::vector<Polygon> subtract_triangle(const Polygon& poly, const std::array<Vector2d, 3>& t) {
  std::vector<Polygon> pieces;
  Polygon rest = poly;
  for (int e = 0; e < 3 && rest.size() >= 3; ++e) {
    const Vector2d& a = t[static_cast<std::size_t>(e)];
    const Vector2d& b = t[static_cast<std::size_t>((e + 1) % 3)];
    Polygon outside = clip_left(rest, b, a);
    if (outside.size() >= 3 && signed_area(outside) > 1e-12) pieces.push_back(std::move(outside));
    rest = clip_left(rest, a, b);
  }
  return pieces;
}

// Where region `k` (or the ground, k = floors.size()) is visible: its polygon minus every
// later region, as convex counter-clockwise pieces.
std::vector<Polygon> visible_pieces(const World& world, std::size_t k, const Bounds2d& bounds) {
  std::vector<Polygon> pieces;
  std::size_t first_later = k + 1;
  if (k == world.floors.size()) {
    pieces.push_back({bounds.min,
                      {bounds.max.x(), bounds.min.y()},
                      bounds.max,
                      {bounds.min.x(), bounds.max.y()}});
    first_later = 0;
  } else {
    for (const auto& t : triangulate(world.floors[k].polygon)) pieces.push_back({t[0], t[1], t[2]});
  }
  for (std::size_t j = first_later; j < world.floors.size(); ++j) {
    for (const auto& t : triangulate(world.floors[j].polygon)) {
      std::vector<Polygon> next;
      for (const Polygon& p : pieces) {
        for (Polygon& q : subtract_triangle(p, t)) next.push_back(std::move(q));
      }
      pieces = std::move(next);
    }
  }
  return pieces;
}

// The region whose floor is under `p` (the last one containing it, as World::floor_z decides:
// even-odd rule), or -1 for the ground.
long region_at(const World& world, const Vector2d& p) {
  for (std::size_t k = world.floors.size(); k-- > 0;) {
    const Polygon& poly = world.floors[k].polygon;
    if (poly.size() < 3) continue;
    bool in = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      const Vector2d& a = poly[i];
      const Vector2d& b = poly[j];
      if ((a.y() > p.y()) != (b.y() > p.y())) {
        const double x = a.x() + (p.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
        if (p.x() < x) in = !in;
      }
    }
    if (in) return static_cast<long>(k);
  }
  return -1;
}

// A segment's parameters in [0, 1] where it meets or touches segment c-d.
void add_cuts(const Vector2d& a, const Vector2d& b, const Vector2d& c, const Vector2d& d,
              std::vector<double>& cuts) {
  const Vector2d r = b - a;
  const Vector2d s = d - c;
  const double len2 = r.squaredNorm();
  for (const Vector2d& p : {c, d}) {  // an end of c-d on a-b
    const double t = (p - a).dot(r) / len2;
    if (t > 0.0 && t < 1.0 && std::abs(cross2(r, p - a)) / std::sqrt(len2) < 1e-7) {
      cuts.push_back(t);
    }
  }
  const double denom = cross2(r, s);
  if (std::abs(denom) < 1e-15) return;
  const double t = cross2(c - a, s) / denom;
  const double u = cross2(c - a, r) / denom;
  if (t > 0.0 && t < 1.0 && u >= 0.0 && u <= 1.0) cuts.push_back(t);
}

void tessellate_floors(const World& world, const Bounds2d& bounds, std::vector<Triangle>& out) {
  for (std::size_t k = 0; k <= world.floors.size(); ++k) {
    const bool ground = k == world.floors.size();
    const double z = ground ? 0.0 : world.floors[k].z_m;
    const Sink sink{out, ground ? 0 : world.floors[k].material,
                    object_id(ObjectKind::kFloor, ground ? kGroundIndex : k)};
    for (const Polygon& p : visible_pieces(world, k, bounds)) {
      for (std::size_t i = 1; i + 1 < p.size(); ++i) {
        sink.tri({p[0].x(), p[0].y(), z}, {p[i].x(), p[i].y(), z}, {p[i + 1].x(), p[i + 1].y(), z});
      }
    }
  }

  // Step faces: every region edge, cut where other regions' edges meet it, gets a vertical face
  // over each piece whose two sides lie at different floor heights.
  std::vector<std::pair<Vector2d, Vector2d>> edges;
  std::vector<std::size_t> owner;
  for (std::size_t k = 0; k < world.floors.size(); ++k) {
    const Polygon p = without_closing_point(world.floors[k].polygon);
    if (p.size() < 3) continue;
    for (std::size_t i = 0; i < p.size(); ++i) {
      edges.emplace_back(p[i], p[(i + 1) % p.size()]);
      owner.push_back(k);
    }
  }
  std::set<std::array<long long, 4>> done;
  const auto key = [](const Vector2d& a, const Vector2d& b) {
    const auto q = [](double v) { return static_cast<long long>(std::llround(v * 1e6)); };
    std::array<long long, 4> ka{q(a.x()), q(a.y()), q(b.x()), q(b.y())};
    std::array<long long, 4> kb{q(b.x()), q(b.y()), q(a.x()), q(a.y())};
    return std::min(ka, kb);
  };
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto& [a, b] = edges[e];
    const double length = (b - a).norm();
    if (length < 1e-9) continue;
    std::vector<double> cuts{0.0, 1.0};
    for (std::size_t f = 0; f < edges.size(); ++f) {
      if (owner[f] != owner[e]) add_cuts(a, b, edges[f].first, edges[f].second, cuts);
    }
    std::sort(cuts.begin(), cuts.end());
    const Vector2d dir = (b - a) / length;
    const Vector2d normal(-dir.y(), dir.x());
    for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
      if ((cuts[c + 1] - cuts[c]) * length < 1e-7) continue;
      const Vector2d p = a + (b - a) * cuts[c];
      const Vector2d q = a + (b - a) * cuts[c + 1];
      if (!done.insert(key(p, q)).second) continue;
      const Vector2d mid = 0.5 * (p + q);
      const long left = region_at(world, mid + normal * 1e-5);
      const long right = region_at(world, mid - normal * 1e-5);
      const double z_left = left < 0 ? 0.0 : world.floors[static_cast<std::size_t>(left)].z_m;
      const double z_right = right < 0 ? 0.0 : world.floors[static_cast<std::size_t>(right)].z_m;
      if (std::abs(z_left - z_right) < 1e-6) continue;
      const double lo = std::min(z_left, z_right);
      const double hi = std::max(z_left, z_right);
      const long high = z_left > z_right ? left : right;  // the face belongs to the higher side
      const Sink sink{
          out, high < 0 ? 0 : world.floors[static_cast<std::size_t>(high)].material,
          object_id(ObjectKind::kStep, high < 0 ? kGroundIndex : static_cast<std::size_t>(high))};
      sink.quad({p.x(), p.y(), lo}, {q.x(), q.y(), lo}, {q.x(), q.y(), hi}, {p.x(), p.y(), hi});
    }
  }
}

}  // namespace

Bounds2d world_bounds(const World& world, double margin_m) {
  Vector2d lo(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  Vector2d hi = -lo;
  const auto add = [&](const Vector2d& p, double r) {
    lo = lo.cwiseMin(p - Vector2d(r, r));
    hi = hi.cwiseMax(p + Vector2d(r, r));
  };
  for (const Wall& w : world.walls) {
    for (const Vector2d& p : w.polyline) add(p, w.thickness_m);
  }
  for (const Box& b : world.boxes) add(b.base_center.head<2>(), 0.5 * b.size.head<2>().norm());
  for (const Cylinder& c : world.cylinders) {
    add(c.start.head<2>(), c.radius_m);
    add((c.start + c.axis.normalized() * c.length_m).head<2>(), c.radius_m);
  }
  for (const FloorRegion& f : world.floors) {
    for (const Vector2d& p : f.polygon) add(p, 0.0);
  }
  for (const Person& p : world.people) {
    for (const Vector2d& q : p.path) add(q, p.radius_m);
  }
  add(world.start.head<2>(), 0.0);
  for (const RouteWaypoint& w : world.route.waypoints) add(w.xy, 0.0);
  return Bounds2d{lo - Vector2d(margin_m, margin_m), hi + Vector2d(margin_m, margin_m)};
}

std::vector<Triangle> tessellate(const World& world) {
  std::vector<Triangle> out;
  for (std::size_t i = 0; i < world.walls.size(); ++i) tessellate_wall(world.walls[i], i, out);
  for (std::size_t i = 0; i < world.boxes.size(); ++i) tessellate_box(world.boxes[i], i, out);
  const Bounds2d bounds = world_bounds(world);
  tessellate_floors(world, bounds, out);
  if (world.ceiling_z_m) {
    // A roof over the building, not over the ground beyond it: a beam out of a window rises into
    // the open sky (no echo), as it would outside a real building.
    const Bounds2d roof = world_bounds(world, 0.0);
    const double z = *world.ceiling_z_m;
    const Sink sink{out, 0, object_id(ObjectKind::kCeiling, 0)};
    sink.quad({roof.min.x(), roof.min.y(), z}, {roof.min.x(), roof.max.y(), z},
              {roof.max.x(), roof.max.y(), z}, {roof.max.x(), roof.min.y(), z});
  }
  return out;
}

std::vector<Triangle> tessellate_for_export(const World& world, int segments) {
  std::vector<Triangle> out = tessellate(world);
  segments = std::max(segments, 3);
  for (std::size_t i = 0; i < world.cylinders.size(); ++i) {
    tessellate_cylinder(world.cylinders[i], i, segments, out);
  }
  return out;
}

std::string world_mesh_ply(const World& world) {
  const std::vector<Triangle> triangles = tessellate_for_export(world, 24);
  std::map<std::tuple<double, double, double>, std::size_t> index;
  std::vector<Vector3d> vertices;
  std::vector<std::array<std::size_t, 3>> faces;
  faces.reserve(triangles.size());
  const auto vertex = [&](const Vector3d& v) {
    const auto [it, added] = index.emplace(std::make_tuple(v.x(), v.y(), v.z()), vertices.size());
    if (added) vertices.push_back(v);
    return it->second;
  };
  for (const Triangle& t : triangles) faces.push_back({vertex(t.a), vertex(t.b), vertex(t.c)});

  std::string out;
  out.reserve(64 * (vertices.size() + faces.size()) + 512);
  out += "ply\nformat ascii 1.0\n";
  out += "comment yawscan-sim world " + (world.name.empty() ? std::string("unnamed") : world.name) +
         "; metres, z up\n";
  for (std::size_t m = 0; m < world.materials.size(); ++m) {
    out += "comment material " + std::to_string(m) + " " + world.materials[m].name + "\n";
  }
  out += "element vertex " + std::to_string(vertices.size()) + "\n";
  out += "property double x\nproperty double y\nproperty double z\n";
  out += "element face " + std::to_string(faces.size()) + "\n";
  out += "property list uchar int vertex_indices\nproperty int material\nproperty uint object\n";
  out += "end_header\n";
  char line[128];
  for (const Vector3d& v : vertices) {
    const int n = std::snprintf(line, sizeof line, "%.6f %.6f %.6f\n", v.x(), v.y(), v.z());
    out.append(line, static_cast<std::size_t>(n));
  }
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const int n = std::snprintf(line, sizeof line, "3 %zu %zu %zu %d %u\n", faces[f][0],
                                faces[f][1], faces[f][2], triangles[f].material,
                                static_cast<unsigned>(triangles[f].object));
    out.append(line, static_cast<std::size_t>(n));
  }
  return out;
}

}  // namespace yawscan::sim::world
