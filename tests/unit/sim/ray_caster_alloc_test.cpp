// Proves RayCaster::cast and BeamModel::measure allocate nothing once the caster is built: this
// binary replaces the global operator new/delete with counting versions.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>
#include <random>

#include "yawscan/sim/world/beam_model.hpp"
#include "yawscan/sim/world/ray_caster.hpp"

namespace {
thread_local long t_allocations = 0;
}  // namespace

// The replacements pair malloc with free; g++ cannot see that and warns about the pairing.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++t_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++t_allocations;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace yawscan::sim::world {
namespace {

TEST(RayCasterAlloc, CastAndMeasureAllocateNothing) {
  World w;
  w.materials.push_back({"default", 0.5});
  Wall wall{{{0, 0}, {10, 0}, {10, 8}, {0, 8}, {0, 0}}, 2.5, 0.2, 0.0, 0, {}};
  wall.openings.push_back(Opening{3.0, 0.9, 0.0, 2.0});
  w.walls.push_back(wall);
  for (int i = 0; i < 20; ++i) {
    w.boxes.push_back(Box{{1.0 + 0.4 * i, 2.0, 0.0}, {0.3, 0.6, 0.8}, 0.1 * i, 0});
  }
  w.cylinders.push_back(Cylinder{{5, 5, 0}, {0, 0, 1}, 2.5, 0.2, 0});
  w.floors.push_back(FloorRegion{{{6, 4}, {10, 4}, {10, 8}, {6, 8}}, 0.1, 0});
  w.ceiling_z_m = 2.5;
  Person p;
  p.path = {{1, 6}, {9, 6}, {9, 1}};
  w.people.push_back(p);
  const RayCaster caster(w);
  BeamModel model(BeamModelConfig{}, 3);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::Vector3d> dirs;
  for (int i = 0; i < 5000; ++i)
    dirs.push_back(Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized());

  const long before = t_allocations;
  int hits = 0;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const Eigen::Vector3d o(5.0, 3.0 + 0.0005 * static_cast<double>(i), 1.0);
    hits += caster.cast(o, dirs[i], 80.0, 0.01 * static_cast<double>(i)).has_value() ? 1 : 0;
    hits += model.measure(caster, o, dirs[i], 0.01 * static_cast<double>(i)).has_value() ? 1 : 0;
  }
  EXPECT_EQ(t_allocations - before, 0);
  EXPECT_GT(hits, 9000);
}

}  // namespace
}  // namespace yawscan::sim::world
