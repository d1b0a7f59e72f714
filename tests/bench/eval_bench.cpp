// Google Benchmark for the eval tool's exact point-to-surface distance on one thread: building
// the hierarchy over a shipped world's ground-truth mesh, and queries for scan-like points (a few
// centimetres off a surface) and for points anywhere, against brute force over every triangle.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "yawscan/eval/surface_distance.hpp"
#include "yawscan/eval/truth_files.hpp"
#include "yawscan/sim/world/mesh.hpp"
#include "yawscan/sim/world/world_loader.hpp"

namespace yawscan::eval {
namespace {

using Eigen::Vector3d;

struct Fixture {
  std::vector<Triangle> triangles;
  std::vector<Vector3d> near_points;  // scan-like: on a surface, +-5 cm
  std::vector<Vector3d> any_points;   // uniform over the world's bounds, z in -1 .. 4 m
};

const Fixture& fixture(const std::string& world_name) {
  static Fixture f = [&] {
    Fixture x;
    auto world = sim::world::load_named_world(world_name);
    if (!world) std::abort();
    auto mesh = parse_world_mesh_ply(sim::world::world_mesh_ply(*world), world_name + ".ply");
    if (!mesh) std::abort();
    x.triangles = std::move(mesh->triangles);
    std::mt19937 rng(3);
    const auto bounds = sim::world::world_bounds(*world, 1.0);
    std::uniform_real_distribution<double> ux(bounds.min.x(), bounds.max.x()),
        uy(bounds.min.y(), bounds.max.y()), uz(-1.0, 4.0), jitter(-0.05, 0.05), bary(0.0, 1.0);
    std::uniform_int_distribution<std::size_t> pick(0, x.triangles.size() - 1);
    for (int i = 0; i < (1 << 16); ++i) {
      const Triangle& t = x.triangles[pick(rng)];
      double s = bary(rng), r = bary(rng);
      if (s + r > 1.0) {
        s = 1.0 - s;
        r = 1.0 - r;
      }
      x.near_points.push_back(t.a + s * (t.b - t.a) + r * (t.c - t.a) +
                              Vector3d(jitter(rng), jitter(rng), jitter(rng)));
      x.any_points.emplace_back(ux(rng), uy(rng), uz(rng));
    }
    return x;
  }();
  return f;
}

void BM_Build(benchmark::State& state) {
  const Fixture& f = fixture("office");
  for (auto _ : state) {
    SurfaceDistance bvh(f.triangles);
    benchmark::DoNotOptimize(bvh.nodes());
  }
  state.counters["triangles"] = static_cast<double>(f.triangles.size());
}
BENCHMARK(BM_Build)->Unit(benchmark::kMillisecond);

void query(benchmark::State& state, const std::vector<Vector3d>& points) {
  const Fixture& f = fixture("office");
  const SurfaceDistance bvh(f.triangles, {static_cast<std::size_t>(state.range(0)),
                                          static_cast<double>(state.range(1)) / 100.0});
  state.counters["pieces"] = static_cast<double>(bvh.pieces());
  std::size_t i = 0;
  double sum = 0.0;
  for (auto _ : state) {
    sum += bvh.distance(points[i]);
    i = (i + 1) & (points.size() - 1);
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
}

void BM_QueryNearSurface(benchmark::State& state) { query(state, fixture("office").near_points); }
// Args: triangles per leaf, longest piece edge in cm (0: no splitting).
BENCHMARK(BM_QueryNearSurface)->Args({4, 0})->Args({1, 100})->Args({4, 100})->Args({4, 50});

void BM_QueryAnywhere(benchmark::State& state) { query(state, fixture("office").any_points); }
BENCHMARK(BM_QueryAnywhere)->Args({4, 0})->Args({4, 100});

void BM_BruteForce(benchmark::State& state) {
  const Fixture& f = fixture("office");
  std::size_t i = 0;
  double sum = 0.0;
  for (auto _ : state) {
    sum += closest_brute_force(f.triangles, f.near_points[i]).distance_m;
    i = (i + 1) & (f.near_points.size() - 1);
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BruteForce);

}  // namespace
}  // namespace yawscan::eval

BENCHMARK_MAIN();
