// Tessellation of the static world: triangle counts of boxes and walls, openings as real holes
// (a wall stays a closed solid around its door and window), export prisms and the PLY file.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>

#include "yawscan/sim/world/mesh.hpp"
#include "yawscan/sim/world/ray_caster.hpp"

namespace yawscan::sim::world {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

World empty_world() {
  World w;
  w.name = "test";
  w.materials.push_back({"default", 0.5});
  return w;
}

std::size_t count_kind(const std::vector<Triangle>& tris, ObjectKind kind) {
  std::size_t n = 0;
  for (const Triangle& t : tris) n += object_kind(t.object) == kind ? 1u : 0u;
  return n;
}

TEST(Mesh, BoxIsTwelveTrianglesAtItsYaw) {
  World w = empty_world();
  w.boxes.push_back(Box{{1, 2, 0.5}, {2, 1, 0.5}, 0.5, 0});
  const auto tris = tessellate(w);
  ASSERT_EQ(count_kind(tris, ObjectKind::kBox), 12u);
  const Eigen::Matrix2d rot = Eigen::Rotation2Dd(0.5).toRotationMatrix();
  for (const Triangle& t : tris) {
    if (object_kind(t.object) != ObjectKind::kBox) continue;
    for (const Vector3d& v : {t.a, t.b, t.c}) {
      const Vector2d local = rot.transpose() * (v.head<2>() - Vector2d(1, 2));
      EXPECT_NEAR(std::abs(local.x()), 1.0, 1e-12);
      EXPECT_NEAR(std::abs(local.y()), 0.5, 1e-12);
      EXPECT_TRUE(std::abs(v.z() - 0.5) < 1e-12 || std::abs(v.z() - 1.0) < 1e-12);
    }
  }
}

TEST(Mesh, PlainWallSegmentIsAClosedSlabOfTwelveTriangles) {
  World w = empty_world();
  w.walls.push_back(Wall{{{0, 0}, {4, 0}}, 2.5, 0.2, 0.0, 0, {}});
  const auto tris = tessellate(w);
  EXPECT_EQ(count_kind(tris, ObjectKind::kWall), 12u);  // 2 faces, top, bottom, 2 ends
}

TEST(Mesh, WallWithDoorAndWindowStaysAClosedSolid) {
  // Rays from anywhere inside the wall's solid part, in every direction, meet the wall itself:
  // no face is missing around the holes (a missing reveal or lintel would let them out).
  World w = empty_world();
  Wall wall{{{0, 0}, {6, 0}, {6, 4}}, 2.5, 0.2, 0.5, 0, {}};
  wall.openings.push_back(Opening{1.0, 0.9, 0.0, 2.0});  // door
  wall.openings.push_back(Opening{3.5, 1.2, 1.0, 2.0});  // window
  wall.openings.push_back(Opening{7.0, 1.0, 0.8, 1.6});  // window on the second segment
  w.walls.push_back(wall);
  const RayCaster caster(w);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int tested = 0;
  for (int i = 0; i < 20000; ++i) {
    // A point inside the first segment's slab, outside its openings.
    const Vector3d o(u(rng) * 6.0, (u(rng) - 0.5) * 0.19, 0.5 + u(rng) * 2.5);
    const double z = o.z() - 0.5;
    const bool in_door = o.x() > 1.0 && o.x() < 1.9 && z < 2.0;
    const bool in_window = o.x() > 3.5 && o.x() < 4.7 && z > 1.0 && z < 2.0;
    if (in_door || in_window) continue;
    const Vector3d d = Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
    const auto hit = caster.cast(o, d, 50.0, 0.0);
    ++tested;
    ASSERT_TRUE(hit.has_value()) << "ray from inside the wall escaped at " << o.transpose()
                                 << " along " << d.transpose();
    EXPECT_EQ(object_kind(hit->object), ObjectKind::kWall);
    EXPECT_LT(hit->range_m, 7.0);
  }
  EXPECT_GT(tested, 10000);
}

TEST(Mesh, FloorRegionsAreCutWhereLaterRegionsWin) {
  World w = empty_world();
  w.floors.push_back(FloorRegion{{{0, 0}, {4, 0}, {4, 4}, {0, 4}}, 0.2, 0});
  w.floors.push_back(FloorRegion{{{1, 1}, {2, 1}, {2, 2}, {1, 2}}, 0.4, 0});
  const auto tris = tessellate(w);
  double area0 = 0.0;
  double area1 = 0.0;
  double ground = 0.0;
  for (const Triangle& t : tris) {
    if (object_kind(t.object) != ObjectKind::kFloor) continue;
    const double a = 0.5 * (t.b - t.a).cross(t.c - t.a).norm();
    const std::uint32_t i = object_index(t.object);
    (i == 0 ? area0 : i == 1 ? area1 : ground) += a;
    if (i == kGroundIndex) {
      EXPECT_EQ(t.a.z(), 0.0);
    } else {
      EXPECT_EQ(t.a.z(), w.floors[i].z_m);
    }
  }
  EXPECT_NEAR(area0, 16.0 - 1.0, 1e-9);
  EXPECT_NEAR(area1, 1.0, 1e-9);
  const Bounds2d b = world_bounds(w);
  EXPECT_NEAR(ground, (b.max - b.min).prod() - 16.0, 1e-9);
  // Step faces: the outer border (16 m long, 0.2 high) and the inner square (4 m, 0.2 high).
  double step_area = 0.0;
  for (const Triangle& t : tris) {
    if (object_kind(t.object) == ObjectKind::kStep) {
      step_area += 0.5 * (t.b - t.a).cross(t.c - t.a).norm();
    }
  }
  EXPECT_NEAR(step_area, 16.0 * 0.2 + 4.0 * 0.2, 1e-9);
}

TEST(Mesh, NonConvexFloorIsTriangulatedToItsArea) {
  World w = empty_world();
  // An L-shaped room, clockwise on purpose (the loader asks for counter-clockwise).
  w.floors.push_back(FloorRegion{{{0, 0}, {0, 4}, {2, 4}, {2, 2}, {5, 2}, {5, 0}}, 0.1, 0});
  double area = 0.0;
  for (const Triangle& t : tessellate(w)) {
    if (t.object == object_id(ObjectKind::kFloor, 0)) {
      area += 0.5 * (t.b - t.a).cross(t.c - t.a).norm();
    }
  }
  EXPECT_NEAR(area, 2.0 * 4.0 + 3.0 * 2.0, 1e-9);
}

// The ceiling is a roof over the building: a beam out of a window rises into the sky.
TEST(Mesh, TheCeilingEndsAtTheBuildingAndAWindowLooksIntoTheSky) {
  World w = empty_world();
  // A 4 m room's west wall, 0.2 m thick, with a window from 0.9 to 2.2 m.
  w.walls.push_back(Wall{{{0, 0}, {0, 4}}, 2.8, 0.2, 0.0, 0, {Opening{1.5, 1.0, 0.9, 2.2}}});
  w.walls.push_back(Wall{{{4, 0}, {4, 4}}, 2.8, 0.2, 0.0, 0, {}});
  w.ceiling_z_m = 2.8;
  const Bounds2d roof = world_bounds(w, 0.0), ground = world_bounds(w);
  double ceiling = 0.0;
  for (const Triangle& t : tessellate(w)) {
    if (object_kind(t.object) != ObjectKind::kCeiling) continue;
    ceiling += 0.5 * (t.b - t.a).cross(t.c - t.a).norm();
    for (const Vector3d& v : {t.a, t.b, t.c}) {
      EXPECT_GE(v.x(), roof.min.x() - 1e-12);
      EXPECT_LE(v.x(), roof.max.x() + 1e-12);
    }
  }
  EXPECT_NEAR(ceiling, (roof.max - roof.min).prod(), 1e-9);
  EXPECT_LT(ceiling, (ground.max - ground.min).prod());
  const RayCaster caster(w);
  // From 0.6 m inside at 0.75 m, up and out through the window: nothing (the ceiling's old 1 m
  // margin met this beam at x = -0.47).
  const Vector3d eye(0.6, 2.0, 0.75), in_window(0.0, 2.0, 1.9);
  EXPECT_FALSE(caster.cast(eye, (in_window - eye).normalized(), 30.0, 0.0).has_value());
  // Up inside the room: the ceiling.
  const auto up = caster.cast(eye, Vector3d(0.3, 0.0, 1.0).normalized(), 30.0, 0.0);
  ASSERT_TRUE(up.has_value());
  EXPECT_EQ(object_kind(up->object), ObjectKind::kCeiling);
}

TEST(Mesh, ExportAddsCylindersAsPrisms) {
  World w = empty_world();
  w.cylinders.push_back(Cylinder{{0, 0, 0}, {0, 0, 1}, 3.0, 0.2, 0});
  w.cylinders.push_back(Cylinder{{0, 1, 2.5}, {1, 0, 0}, 5.0, 0.05, 0});
  EXPECT_EQ(count_kind(tessellate(w), ObjectKind::kCylinder), 0u);
  const auto tris = tessellate_for_export(w, 12);
  EXPECT_EQ(count_kind(tris, ObjectKind::kCylinder), 2u * 12u * 4u);
  for (const Triangle& t : tris) {
    if (t.object != object_id(ObjectKind::kCylinder, 1)) continue;
    for (const Vector3d& v : {t.a, t.b, t.c}) {
      EXPECT_LE(std::hypot(v.y() - 1.0, v.z() - 2.5), 0.05 + 1e-12);
      EXPECT_GE(v.x(), -1e-12);
      EXPECT_LE(v.x(), 5.0 + 1e-12);
    }
  }
}

TEST(Mesh, PlyHeaderCountsMatchTheBody) {
  World w = empty_world();
  w.materials.push_back({"white", 0.8});
  w.walls.push_back(Wall{{{0, 0}, {4, 0}, {4, 3}}, 2.5, 0.1, 0.0, 1, {Opening{1.0, 0.9, 0, 2}}});
  w.boxes.push_back(Box{{2, 1, 0}, {1, 0.5, 0.7}, 0.3, 1});
  w.cylinders.push_back(Cylinder{{3, 2, 0}, {0, 0, 1}, 2.5, 0.15, 0});
  w.ceiling_z_m = 2.5;
  const std::string ply = world_mesh_ply(w);
  std::istringstream in(ply);
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, "ply");
  std::size_t vertices = 0;
  std::size_t faces = 0;
  while (std::getline(in, line) && line != "end_header") {
    std::sscanf(line.c_str(), "element vertex %zu", &vertices);
    std::sscanf(line.c_str(), "element face %zu", &faces);
  }
  ASSERT_EQ(line, "end_header");
  EXPECT_EQ(faces, tessellate_for_export(w, 24).size());
  EXPECT_GT(vertices, 0u);
  EXPECT_LT(vertices, 3 * faces);  // vertices are shared
  for (std::size_t i = 0; i < vertices; ++i) {
    double x = 0, y = 0, z = 0;
    ASSERT_TRUE(std::getline(in, line));
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf %lf %lf", &x, &y, &z), 3) << line;
  }
  for (std::size_t i = 0; i < faces; ++i) {
    std::size_t n = 0, a = 0, b = 0, c = 0;
    int material = -1;
    unsigned object = 0;
    ASSERT_TRUE(std::getline(in, line));
    ASSERT_EQ(
        std::sscanf(line.c_str(), "%zu %zu %zu %zu %d %u", &n, &a, &b, &c, &material, &object), 6)
        << line;
    EXPECT_EQ(n, 3u);
    EXPECT_LT(std::max({a, b, c}), vertices);
    EXPECT_TRUE(material == 0 || material == 1);
  }
  EXPECT_FALSE(std::getline(in, line));
}

}  // namespace
}  // namespace yawscan::sim::world
