// Exact point-to-surface distances: the closest point in each region of a triangle, degenerate
// triangles, and the bounding volume hierarchy against brute force on random and world meshes.
#include "yawscan/eval/surface_distance.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "yawscan/eval/truth_files.hpp"
#include "yawscan/sim/world/mesh.hpp"
#include "yawscan/sim/world/world_loader.hpp"

namespace yawscan::eval {
namespace {

using Eigen::Vector3d;

const Triangle kTri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

TEST(ClosestPointOnTriangle, FindsTheFaceEdgeOrVertexNearest) {
  const auto near = [](const Vector3d& p, const Vector3d& want) {
    return (closest_point_on_triangle(p, kTri) - want).norm() < 1e-12;
  };
  EXPECT_TRUE(near({0.2, 0.3, 1.5}, {0.2, 0.3, 0}));   // above the face
  EXPECT_TRUE(near({0.2, 0.3, -0.5}, {0.2, 0.3, 0}));  // below it
  EXPECT_TRUE(near({-1, -2, 0.3}, {0, 0, 0}));         // vertex a
  EXPECT_TRUE(near({3, -0.5, 0}, {1, 0, 0}));          // vertex b
  EXPECT_TRUE(near({-0.1, 4, 1}, {0, 1, 0}));          // vertex c
  EXPECT_TRUE(near({0.5, -1, 0.3}, {0.5, 0, 0}));      // edge ab
  EXPECT_TRUE(near({-2, 0.25, -1}, {0, 0.25, 0}));     // edge ac
  EXPECT_TRUE(near({1, 1, 0.7}, {0.5, 0.5, 0}));       // edge bc
}

TEST(ClosestPointOnTriangle, DegenerateTrianglesAreTheirSegmentOrPoint) {
  const Triangle segment{{0, 0, 0}, {2, 0, 0}, {1, 0, 0}};
  EXPECT_LT((closest_point_on_triangle({1.5, 1, 0}, segment) - Vector3d(1.5, 0, 0)).norm(), 1e-12);
  EXPECT_LT((closest_point_on_triangle({3, 1, 0}, segment) - Vector3d(2, 0, 0)).norm(), 1e-12);
  const Triangle point{{1, 2, 3}, {1, 2, 3}, {1, 2, 3}};
  EXPECT_LT((closest_point_on_triangle({0, 0, 0}, point) - Vector3d(1, 2, 3)).norm(), 1e-12);
}

TEST(SurfaceDistance, WithoutTrianglesEverythingIsInfinitelyFar) {
  const SurfaceDistance none({});
  EXPECT_TRUE(std::isinf(none.distance({1, 2, 3})));
  EXPECT_EQ(none.nodes(), 0u);
}

TEST(SurfaceDistance, ReportsTheCallersTriangleIndexAndPoint) {
  std::vector<Triangle> tris{
      kTri, {{0, 0, 5}, {1, 0, 5}, {0, 1, 5}}, {{9, 9, 9}, {9, 9, 9.5}, {9.5, 9, 9}}};
  const SurfaceDistance bvh(tris, {1, 0.3});
  const SurfaceHit hit = bvh.closest({0.1, 0.1, 4.0});
  EXPECT_EQ(hit.triangle, 1u);
  EXPECT_NEAR(hit.distance_m, 1.0, 1e-12);
  EXPECT_LT((hit.point - Vector3d(0.1, 0.1, 5)).norm(), 1e-12);
}

std::vector<Triangle> random_soup(std::mt19937& rng, std::size_t n) {
  std::uniform_real_distribution<double> centre(-20.0, 20.0), offset(-2.0, 2.0);
  std::vector<Triangle> tris;
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3d c(centre(rng), centre(rng), centre(rng) * 0.2);
    tris.push_back({c + Vector3d(offset(rng), offset(rng), offset(rng)),
                    c + Vector3d(offset(rng), offset(rng), offset(rng)),
                    c + Vector3d(offset(rng), offset(rng), offset(rng))});
  }
  tris.push_back({{1, 1, 1}, {1, 1, 1}, {3, 1, 1}});  // a degenerate one among them
  return tris;
}

TEST(SurfaceDistance, MatchesBruteForceOnRandomTrianglesForAnyLeafSizeAndSplitting) {
  std::mt19937 rng(7);
  const std::vector<Triangle> tris = random_soup(rng, 400);
  std::uniform_real_distribution<double> u(-25.0, 25.0);
  std::vector<Vector3d> points;
  for (int i = 0; i < 2000; ++i) points.emplace_back(u(rng), u(rng), u(rng) * 0.3);
  for (const SurfaceDistanceConfig config :
       {SurfaceDistanceConfig{1, 1.0}, SurfaceDistanceConfig{4, 0.0}, SurfaceDistanceConfig{4, 1.0},
        SurfaceDistanceConfig{16, 0.3}}) {
    const SurfaceDistance bvh(tris, config);
    EXPECT_EQ(bvh.size(), tris.size());
    if (config.max_edge_m > 0) {
      EXPECT_GT(bvh.pieces(), tris.size());
    }
    for (const Vector3d& p : points) {
      const SurfaceHit want = closest_brute_force(tris, p);
      const SurfaceHit got = bvh.closest(p);
      ASSERT_NEAR(got.distance_m, want.distance_m, 1e-12)
          << "leaf " << config.leaf_triangles << ", max edge " << config.max_edge_m;
      ASSERT_LT(got.triangle, tris.size());
      EXPECT_NEAR((closest_point_on_triangle(p, tris[got.triangle]) - p).norm(), got.distance_m,
                  1e-12);
    }
  }
}

TEST(SurfaceDistance, MatchesBruteForceOnAShippedWorldMeshNearAndFarFromItsSurfaces) {
  auto world = sim::world::load_named_world("office");
  ASSERT_TRUE(world) << world.error().message;
  auto mesh = parse_world_mesh_ply(sim::world::world_mesh_ply(*world), "office.ply");
  ASSERT_TRUE(mesh) << mesh.error().message;
  const std::vector<Triangle>& tris = mesh->triangles;
  ASSERT_GT(tris.size(), 100u);
  const SurfaceDistance bvh(tris);
  EXPECT_GT(bvh.pieces(), tris.size());  // the floor and the long walls are cut
  const auto bounds = sim::world::world_bounds(*world, 2.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(bounds.min.x(), bounds.max.x()),
      uy(bounds.min.y(), bounds.max.y()), uz(-1.0, 4.0), jitter(-0.05, 0.05), bary(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> pick(0, tris.size() - 1);
  for (int i = 0; i < 1500; ++i) {
    Vector3d p;
    if (i % 2 == 0) {
      p = {ux(rng), uy(rng), uz(rng)};
    } else {  // a few centimetres off a surface, as scan points are
      const Triangle& t = tris[pick(rng)];
      double s = bary(rng), r = bary(rng);
      if (s + r > 1.0) {
        s = 1.0 - s;
        r = 1.0 - r;
      }
      p = t.a + s * (t.b - t.a) + r * (t.c - t.a) + Vector3d(jitter(rng), jitter(rng), jitter(rng));
    }
    ASSERT_NEAR(bvh.distance(p), closest_brute_force(tris, p).distance_m, 1e-12) << p.transpose();
  }
}

}  // namespace
}  // namespace yawscan::eval
