// Exact distance from points to a set of triangles (the true surfaces of a world): a bounding
// volume hierarchy built once, then each query finds the closest point on the closest triangle.
#pragma once

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace yawscan::eval {

struct Triangle {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
};

// The point of `t` closest to `p` (Ericson, "Real-Time Collision Detection", 5.1.5); degenerate
// triangles (a segment or a point) give the closest point of that segment or point.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Triangle& t);

struct SurfaceHit {
  double distance_m = std::numeric_limits<double>::infinity();     // infinity: no triangles
  Eigen::Vector3d point = Eigen::Vector3d::Zero();                 // the closest surface point
  std::size_t triangle = std::numeric_limits<std::size_t>::max();  // index as given
};

// Every triangle tried: the reference the hierarchy is tested against.
SurfaceHit closest_brute_force(std::span<const Triangle> triangles, const Eigen::Vector3d& p);

struct SurfaceDistanceConfig {
  std::size_t leaf_triangles = 4;  // at most this many triangles per leaf (>= 1)
  // Triangles with a longer edge are halved (longest edge first) until none is, at most 2^12
  // pieces each, for tighter boxes; the distances stay exact. <= 0: no splitting.
  double max_edge_m = 1.0;
};

// Build once (O(n log n) in the pieces), then query from any number of threads (const, no
// allocation).
class SurfaceDistance {
 public:
  explicit SurfaceDistance(std::vector<Triangle> triangles, SurfaceDistanceConfig config = {});

  SurfaceHit closest(const Eigen::Vector3d& p) const;
  double distance(const Eigen::Vector3d& p) const { return closest(p).distance_m; }
  // Whether the open segment from `a` to `b`, shortened by `margin_m` at b's end, crosses a
  // triangle (line of sight: b is visible from a when it does not).
  bool segment_hits(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double margin_m) const;

  std::size_t size() const { return input_size_; }          // triangles given
  std::size_t pieces() const { return triangles_.size(); }  // after splitting
  std::size_t nodes() const { return nodes_.size(); }

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    std::uint32_t first = 0;  // leaf: first triangle; inner: the right child (left is next)
    std::uint32_t count = 0;  // leaf: triangles (> 0); inner: 0
  };
  std::uint32_t build(std::uint32_t begin, std::uint32_t end, const std::vector<Triangle>& input,
                      const std::vector<Eigen::Vector3d>& mid);

  static constexpr int kMaxSplitDepth = 12;

  std::size_t leaf_;
  std::size_t input_size_ = 0;
  std::vector<Triangle> triangles_;  // pieces, in hierarchy order
  std::vector<std::size_t> order_;   // triangles_[i] is (a piece of) the caller's order_[i]
  std::vector<Node> nodes_;          // nodes_[0] is the root
};

}  // namespace yawscan::eval
