// The static world as triangles: walls with their openings cut out, boxes, floors with the step
// faces between regions, the ceiling. The ray caster's input (cylinders stay analytic there) and,
// with cylinders as prisms, the ground-truth mesh file world_mesh.ply (docs/worlds.md).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "yawscan/sim/world/world.hpp"

namespace yawscan::sim::world {

// What a triangle or a ray hit belongs to: the kind in the top 8 bits, the index of the thing in
// its World vector (walls, boxes, cylinders, floors, people) in the low 24 bits.
enum class ObjectKind : std::uint32_t {
  kWall = 1,
  kBox = 2,
  kCylinder = 3,
  kFloor = 4,  // index: the FloorRegion; kGroundIndex: the floor at 0 outside every region
  kStep = 5,   // a vertical face where two floor heights meet; index: the region on its higher side
  kCeiling = 6,  // index 0
  kPerson = 7,
};
inline constexpr std::uint32_t kGroundIndex = 0xFFFFFF;

constexpr std::uint32_t object_id(ObjectKind kind, std::size_t index) {
  return (static_cast<std::uint32_t>(kind) << 24) | (static_cast<std::uint32_t>(index) & 0xFFFFFFu);
}
constexpr ObjectKind object_kind(std::uint32_t id) { return static_cast<ObjectKind>(id >> 24); }
constexpr std::uint32_t object_index(std::uint32_t id) { return id & 0xFFFFFFu; }

struct Triangle {
  Eigen::Vector3d a, b, c;
  int material = 0;
  std::uint32_t object = 0;
};

// The static world without cylinders and people. Walls: both faces, ends, top and bottom, and the
// reveals of every opening (a door is a gap from the wall's base to head_m, a window from sill_m
// to head_m); at an interior polyline joint (and where a closed polyline meets its start) both
// segments run on by half the thickness so that corners are closed. Boxes: 12 triangles each.
// Floors: each region's visible part (later regions win where they overlap) at z_m, the floor at 0
// outside every region over the world's bounding box plus 1 m, and a vertical step face wherever
// the floor height changes across a region border. The ceiling, if set, over the world's
// bounding box without the margin (a roof over the building; beyond it, the sky).
std::vector<Triangle> tessellate(const World& world);

// tessellate() plus every cylinder as a closed prism of `segments` sides (>= 3).
std::vector<Triangle> tessellate_for_export(const World& world, int segments = 16);

// The static world (tessellate_for_export with 24 sides) as an ASCII PLY file: shared vertices
// in metres (x, y, z as double), faces as vertex index triples with their material index and
// object id (format in docs/worlds.md, "Ground truth").
std::string world_mesh_ply(const World& world);

// The rectangle around everything in the world plus `margin_m` (the ground: 1 m; the ceiling: 0).
struct Bounds2d {
  Eigen::Vector2d min{0, 0};
  Eigen::Vector2d max{0, 0};
};
Bounds2d world_bounds(const World& world, double margin_m = 1.0);

}  // namespace yawscan::sim::world
