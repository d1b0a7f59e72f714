// Ray casting in a World: a bounding volume hierarchy (binned SAH) over the static triangles of
// tessellate() and the analytic cylinders, plus the people as vertical cylinders that move with
// the simulated time (a ray starting inside one hits them at range 0: the simulated people walk
// into the robot and its sensors). Const and thread-safe after construction; a cast allocates
// nothing.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "yawscan/sim/world/mesh.hpp"
#include "yawscan/sim/world/world.hpp"

namespace yawscan::sim::world {

struct RayHit {
  double range_m = 0.0;             // along the unit direction
  Eigen::Vector3d point{0, 0, 0};   // origin + range_m * direction
  Eigen::Vector3d normal{0, 0, 1};  // unit, facing the ray (dot(normal, dir) <= 0)
  double reflectivity = 0.5;        // of the surface's material
  std::uint32_t object = 0;         // object_id() (mesh.hpp)
  bool dynamic = false;             // a person
};

class RayCaster {
 public:
  // Keeps its own copy of the world (people are positioned with World::person_at).
  explicit RayCaster(const World& world);

  // The nearest surface along the ray within (0, max_range_m], at simulated time `time_s` (where
  // the people are). Surfaces are two-sided; a ray from inside a box or cylinder hits its inside.
  std::optional<RayHit> cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& unit_direction,
                             double max_range_m, double time_s) const;

  // The same, by testing every primitive in turn: the reference the BVH is checked against.
  std::optional<RayHit> cast_brute_force(const Eigen::Vector3d& origin,
                                         const Eigen::Vector3d& unit_direction, double max_range_m,
                                         double time_s) const;

  std::size_t triangle_count() const { return triangles_.size(); }
  std::size_t cylinder_count() const { return cylinders_.size(); }
  std::size_t node_count() const { return nodes_.size(); }
  const World& world() const { return world_; }

 private:
  struct Tri {
    Eigen::Vector3d a, e1, e2;  // a, b - a, c - a
    Eigen::Vector3d normal;     // unit, (b - a) x (c - a)
    double reflectivity;
    std::uint32_t object;
  };
  struct Cyl {
    Eigen::Vector3d start, axis;  // axis unit
    double length_m, radius_m;
    double reflectivity;
    std::uint32_t object;
  };
  struct Node {
    std::array<double, 3> lo, hi;
    std::uint32_t first;  // leaf: first index into refs_; inner: the right child (left is +1)
    std::uint16_t count;  // leaf: number of primitives; inner: 0
    std::uint16_t axis;
  };
  struct Walker {  // the people's bounds: a ray that misses them skips person_at
    Eigen::Vector2d lo, hi;
    std::size_t index;
    double reflectivity;
  };
  struct Candidate;

  void build();
  std::uint32_t build_node(std::vector<std::uint32_t>& refs, std::size_t begin, std::size_t end,
                           const std::vector<std::array<double, 6>>& boxes,
                           const std::vector<Eigen::Vector3d>& centroids, int depth);
  void test_primitive(std::uint32_t ref, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                      Candidate& best) const;
  void test_people(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double time_s,
                   Candidate& best) const;
  std::optional<RayHit> finish(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                               const Candidate& best) const;

  World world_;
  std::vector<Tri> triangles_;
  std::vector<Cyl> cylinders_;  // static cylinders; references >= triangles_.size()
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> refs_;
  std::vector<Walker> walkers_;
};

}  // namespace yawscan::sim::world
