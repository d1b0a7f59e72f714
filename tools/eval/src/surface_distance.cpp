// SurfaceDistance (see header): a median-split bounding volume hierarchy over triangles, searched
// nearer child first and pruned by the box distance, with exact point-triangle distances.
#include "yawscan/eval/surface_distance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace yawscan::eval {

namespace {

using Eigen::Vector3d;

Vector3d closest_on_segment(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  if (!(len2 > 0.0)) return a;
  return a + std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) * ab;
}

Eigen::AlignedBox3d box_of(const Triangle& t) {
  Eigen::AlignedBox3d box(t.a);
  box.extend(t.b);
  box.extend(t.c);
  return box;
}

}  // namespace

Vector3d closest_point_on_triangle(const Vector3d& p, const Triangle& t) {
  const Vector3d& a = t.a;
  const Vector3d& b = t.b;
  const Vector3d& c = t.c;
  const Vector3d ab = b - a;
  const Vector3d ac = c - a;
  // A triangle without area: its closest point is on one of its sides.
  if (!(ab.cross(ac).squaredNorm() > 1e-24 * ab.squaredNorm() * ac.squaredNorm())) {
    Vector3d best = closest_on_segment(p, a, b);
    for (const Vector3d& q : {closest_on_segment(p, b, c), closest_on_segment(p, c, a)}) {
      if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
    }
    return best;
  }
  // Voronoi regions of the vertices, the edges and the face.
  const Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

SurfaceHit closest_brute_force(std::span<const Triangle> triangles, const Vector3d& p) {
  SurfaceHit best;
  double best2 = best.distance_m;
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const Vector3d q = closest_point_on_triangle(p, triangles[i]);
    const double d2 = (q - p).squaredNorm();
    if (d2 < best2) {
      best2 = d2;
      best.point = q;
      best.triangle = i;
    }
  }
  best.distance_m = std::sqrt(best2);
  return best;
}

SurfaceDistance::SurfaceDistance(std::vector<Triangle> triangles, SurfaceDistanceConfig config)
    : leaf_(std::max<std::size_t>(config.leaf_triangles, 1)) {
  input_size_ = triangles.size();
  if (triangles.empty()) return;
  // Large triangles (floors, ceilings, long walls) cut into pieces: the pieces cover exactly the
  // same surface, and their tight boxes keep the hierarchy's boxes small.
  std::vector<Triangle> pieces;
  std::vector<std::size_t> source;
  pieces.reserve(triangles.size());
  source.reserve(triangles.size());
  const double max_edge2 = config.max_edge_m > 0.0 ? config.max_edge_m * config.max_edge_m
                                                   : std::numeric_limits<double>::infinity();
  std::vector<std::pair<Triangle, int>> todo;
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    todo.assign(1, {triangles[i], 0});
    while (!todo.empty()) {
      auto [t, depth] = todo.back();
      todo.pop_back();
      const double ab = (t.b - t.a).squaredNorm(), bc = (t.c - t.b).squaredNorm(),
                   ca = (t.a - t.c).squaredNorm();
      const double longest = std::max({ab, bc, ca});
      if (!(longest > max_edge2) || depth >= kMaxSplitDepth) {
        pieces.push_back(t);
        source.push_back(i);
        continue;
      }
      // Halve the longest edge: (a, b, c) with ab longest -> (a, m, c) and (m, b, c).
      if (bc >= ab && bc >= ca) t = {t.b, t.c, t.a};
      if (ca > ab && ca > bc) t = {t.c, t.a, t.b};
      const Vector3d m = 0.5 * (t.a + t.b);
      todo.push_back({{t.a, m, t.c}, depth + 1});
      todo.push_back({{m, t.b, t.c}, depth + 1});
    }
  }
  if (pieces.size() >= std::numeric_limits<std::uint32_t>::max()) {
    throw std::length_error("SurfaceDistance: more than 2^32 - 2 triangle pieces");
  }
  std::vector<Vector3d> mid(pieces.size());
  order_.resize(pieces.size());
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    mid[i] = (pieces[i].a + pieces[i].b + pieces[i].c) / 3.0;
    order_[i] = i;
  }
  nodes_.reserve(2 * (pieces.size() / leaf_ + 1));
  build(0, static_cast<std::uint32_t>(pieces.size()), pieces, mid);
  triangles_.reserve(pieces.size());
  for (std::size_t& i : order_) {
    triangles_.push_back(pieces[i]);
    i = source[i];  // from here on: the caller's index
  }
}

std::uint32_t SurfaceDistance::build(std::uint32_t begin, std::uint32_t end,
                                     const std::vector<Triangle>& input,
                                     const std::vector<Vector3d>& mid) {
  const auto self = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  // `order_` holds piece indices here; the pieces are copied in this order at the end.
  Eigen::AlignedBox3d box = box_of(input[order_[begin]]);
  Eigen::AlignedBox3d centres(mid[order_[begin]]);
  for (std::uint32_t i = begin + 1; i < end; ++i) {
    box.extend(box_of(input[order_[i]]));
    centres.extend(mid[order_[i]]);
  }
  nodes_[self].box = box;
  if (end - begin <= leaf_) {
    nodes_[self].first = begin;
    nodes_[self].count = end - begin;
  } else {
    int axis = 0;
    centres.sizes().maxCoeff(&axis);
    const std::uint32_t half = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + half, order_.begin() + end,
                     [&](std::size_t l, std::size_t r) { return mid[l][axis] < mid[r][axis]; });
    build(begin, half, input, mid);
    const std::uint32_t right = build(half, end, input, mid);
    nodes_[self].first = right;
    nodes_[self].count = 0;
  }
  return self;
}

namespace {

// Möller–Trumbore: the ray parameter of the hit in (eps, t_max), or none.
bool ray_hits(const Vector3d& o, const Vector3d& d, double t_max, const Triangle& tri) {
  const Vector3d e1 = tri.b - tri.a, e2 = tri.c - tri.a;
  const Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-12) return false;
  const double inv = 1.0 / det;
  const Vector3d s = o - tri.a;
  const double u = s.dot(p) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const Vector3d q = s.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = e2.dot(q) * inv;
  return t > 1e-9 && t < t_max;
}

// Slab test of the segment o + t d, t in [0, t_max], against a box.
bool ray_box(const Vector3d& o, const Vector3d& inv_d, double t_max, const Eigen::AlignedBox3d& b) {
  double lo = 0.0, hi = t_max;
  for (int k = 0; k < 3; ++k) {
    double t0 = (b.min()[k] - o[k]) * inv_d[k], t1 = (b.max()[k] - o[k]) * inv_d[k];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
    if (lo > hi) return false;
  }
  return true;
}

}  // namespace

bool SurfaceDistance::segment_hits(const Vector3d& a, const Vector3d& b, double margin_m) const {
  if (nodes_.empty()) return false;
  const double len = (b - a).norm();
  if (len <= margin_m) return false;
  const Vector3d d = (b - a) / len;
  const double t_max = len - margin_m;
  const Vector3d inv_d(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
  std::array<std::uint32_t, 72> stack{};
  std::size_t top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!ray_box(a, inv_d, t_max, node.box)) continue;
    if (node.count > 0) {
      for (std::uint32_t i = node.first; i < node.first + node.count; ++i)
        if (ray_hits(a, d, t_max, triangles_[i])) return true;
      continue;
    }
    const std::uint32_t index = std::uint32_t(&node - nodes_.data());
    stack[top++] = index + 1;
    stack[top++] = node.first;
  }
  return false;
}

SurfaceHit SurfaceDistance::closest(const Vector3d& p) const {
  SurfaceHit best;
  if (nodes_.empty()) return best;
  double best2 = best.distance_m;
  // The hierarchy is balanced (median splits): depth <= 32, at most depth + 1 entries wait.
  std::array<std::uint32_t, 72> stack{};
  std::array<double, 72> stack_d2{};
  std::size_t top = 0;
  stack[top] = 0;
  stack_d2[top++] = nodes_[0].box.squaredExteriorDistance(p);
  while (top > 0) {
    --top;
    if (stack_d2[top] >= best2) continue;
    const std::uint32_t index = stack[top];
    const Node& node = nodes_[index];
    if (node.count > 0) {
      for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
        const Vector3d q = closest_point_on_triangle(p, triangles_[i]);
        const double d2 = (q - p).squaredNorm();
        if (d2 < best2) {
          best2 = d2;
          best.point = q;
          best.triangle = order_[i];
        }
      }
      continue;
    }
    const std::uint32_t l = index + 1;
    const std::uint32_t r = node.first;
    const double dl = nodes_[l].box.squaredExteriorDistance(p);
    const double dr = nodes_[r].box.squaredExteriorDistance(p);
    // The nearer child on top: it is searched first and tightens the bound for the other.
    const bool left_first = dl <= dr;
    const std::uint32_t near_i = left_first ? l : r;
    const std::uint32_t far_i = left_first ? r : l;
    const double near_d2 = left_first ? dl : dr;
    const double far_d2 = left_first ? dr : dl;
    if (far_d2 < best2) {
      stack[top] = far_i;
      stack_d2[top++] = far_d2;
    }
    if (near_d2 < best2) {
      stack[top] = near_i;
      stack_d2[top++] = near_d2;
    }
  }
  best.distance_m = std::sqrt(best2);
  return best;
}

}  // namespace yawscan::eval
