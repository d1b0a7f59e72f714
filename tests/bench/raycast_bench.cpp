// Google Benchmark for the world's ray caster on one thread: rays per second for LMS-like fans
// (181 beams over 180 degrees) from random poses in an office-like building built here in code
// (rooms, doors, windows, desks, chairs, shelves, pillars, pipes, people), against the issue's
// 1 M rays/s target and the 13,575 rays/s real time needs at 1 degree.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "yawscan/sim/world/beam_model.hpp"
#include "yawscan/sim/world/ray_caster.hpp"
#include "yawscan/sim/world/world_loader.hpp"

namespace yawscan::sim::world {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

void add_desk(World& w, double x, double y, double yaw) {
  const Eigen::Rotation2Dd r(yaw);
  const auto at = [&](double lx, double ly, double z) {
    const Vector2d p = Vector2d(x, y) + r * Vector2d(lx, ly);
    return Vector3d(p.x(), p.y(), z);
  };
  w.boxes.push_back(Box{at(0, 0, 0.72), {1.6, 0.8, 0.03}, yaw, 2});
  for (const double sx : {-0.75, 0.75}) {
    for (const double sy : {-0.35, 0.35}) {
      w.boxes.push_back(Box{at(sx, sy, 0.0), {0.05, 0.05, 0.72}, yaw, 3});
    }
  }
  // A chair in front of it: seat, back, four legs.
  w.boxes.push_back(Box{at(0, -0.7, 0.45), {0.45, 0.45, 0.05}, yaw, 3});
  w.boxes.push_back(Box{at(0, -0.92, 0.5), {0.45, 0.04, 0.45}, yaw, 3});
  for (const double sx : {-0.2, 0.2}) {
    for (const double sy : {-0.9, -0.5}) {
      w.boxes.push_back(Box{at(sx, sy, 0.0), {0.03, 0.03, 0.45}, yaw, 3});
    }
  }
  // A monitor.
  w.boxes.push_back(Box{at(0, 0.25, 0.75), {0.55, 0.05, 0.35}, yaw, 4});
}

void add_shelf(World& w, double x, double y, double yaw) {
  const Eigen::Rotation2Dd r(yaw);
  const auto at = [&](double lx, double z) {
    const Vector2d p = Vector2d(x, y) + r * Vector2d(lx, 0.0);
    return Vector3d(p.x(), p.y(), z);
  };
  for (const double sx : {-0.5, 0.5}) w.boxes.push_back(Box{at(sx, 0.0), {0.02, 0.4, 2.0}, yaw, 2});
  for (int i = 0; i < 5; ++i) {
    w.boxes.push_back(Box{at(0, 0.05 + 0.45 * i), {1.0, 0.4, 0.02}, yaw, 2});
  }
  for (int i = 0; i < 4; ++i) {  // files on the shelves
    w.boxes.push_back(
        Box{at(-0.2 + 0.1 * i, 0.07 + 0.45 * i), {0.08, 0.3, 0.3}, yaw, i % 2 ? 4 : 1});
  }
}

// About 20 x 15 m: a corridor along x with four rooms either side, doors into every room,
// windows in the outer walls, two desks and a shelf per room, pillars, pipes under the ceiling,
// a raised floor in one room and four people walking.
World office() {
  World w;
  w.name = "bench-office";
  w.materials = {{"default", 0.5}, {"white", 0.8},  {"wood", 0.4},
                 {"metal", 0.3},   {"black", 0.06}, {"cloth", 0.25}};
  const double h = 2.8;
  w.ceiling_z_m = h;
  Wall outer{{{0, 0}, {20, 0}, {20, 15}, {0, 15}, {0, 0}}, h, 0.25, 0.0, 1, {}};
  for (int i = 0; i < 4; ++i) {
    outer.openings.push_back(Opening{1.5 + 5.0 * i, 1.8, 0.9, 2.2});         // south windows
    outer.openings.push_back(Opening{35.0 + 1.5 + 5.0 * i, 1.8, 0.9, 2.2});  // north windows
  }
  outer.openings.push_back(Opening{20.0 + 7.0, 1.2, 0.0, 2.1});  // east entrance
  w.walls.push_back(outer);
  for (const double y : {6.5, 8.5}) {
    Wall side{{{0, y}, {20, y}}, h, 0.12, 0.0, 1, {}};
    for (int i = 0; i < 4; ++i) side.openings.push_back(Opening{1.0 + 5.0 * i, 0.9, 0.0, 2.05});
    w.walls.push_back(side);
  }
  for (const double x : {5.0, 10.0, 15.0}) {
    w.walls.push_back(Wall{{{x, 0}, {x, 6.5}}, h, 0.12, 0.0, 1, {Opening{4.5, 0.9, 0, 2.05}}});
    w.walls.push_back(Wall{{{x, 8.5}, {x, 15}}, h, 0.12, 0.0, 1, {}});
  }
  for (int i = 0; i < 4; ++i) {
    const double x0 = 5.0 * i;
    add_desk(w, x0 + 1.5, 2.0, 0.0);
    add_desk(w, x0 + 3.5, 4.0, std::numbers::pi);
    add_shelf(w, x0 + 4.5, 5.5, std::numbers::pi / 2);
    add_desk(w, x0 + 1.5, 13.0, std::numbers::pi);
    add_desk(w, x0 + 3.5, 10.5, 0.3);
    add_shelf(w, x0 + 0.5, 9.5, -std::numbers::pi / 2);
  }
  for (const double x : {2.5, 7.5, 12.5, 17.5}) {
    w.cylinders.push_back(Cylinder{{x, 7.0, 0.0}, {0, 0, 1}, h, 0.2, 1});  // pillars
  }
  w.cylinders.push_back(Cylinder{{0.2, 7.2, 2.6}, {1, 0, 0}, 19.6, 0.08, 3});  // pipes
  w.cylinders.push_back(Cylinder{{0.2, 7.8, 2.55}, {1, 0, 0}, 19.6, 0.05, 3});
  w.cylinders.push_back(Cylinder{{0.2, 8.2, 2.65}, {1, 0, 0}, 19.6, 0.03, 3});
  for (int i = 0; i < 4; ++i) {
    w.cylinders.push_back(Cylinder{{2.0 + 5.0 * i, 0.3, 2.5}, {0, 1, 0}, 6.0, 0.04, 3});
  }
  w.floors.push_back(FloorRegion{{{15, 8.5}, {20, 8.5}, {20, 15}, {15, 15}}, 0.15, 2});
  const std::vector<std::vector<Vector2d>> paths = {{{1, 7.5}, {19, 7.5}},
                                                    {{18, 7.2}, {2, 7.8}},
                                                    {{1.5, 1}, {4, 3}, {3, 5.5}},
                                                    {{16, 10}, {19, 13}}};
  for (std::size_t i = 0; i < paths.size(); ++i) {
    Person p;
    p.path = paths[i];
    p.speed_m_s = 1.0 + 0.15 * static_cast<double>(i);
    p.loop = i % 2 == 0;
    p.material = 5;
    w.people.push_back(p);
  }
  w.start = {2, 7.5, 0};
  return w;
}

const World& bench_world() {
  static const World w = office();
  return w;
}
const RayCaster& bench_caster() {
  static const RayCaster c(bench_world());
  return c;
}

struct Fan {
  Vector3d origin;
  std::vector<Vector3d> dirs;  // 181 beams over 180 degrees
  Vector3d across;             // the fan plane's normal: where the neighbouring beam lies
};

// Random scanner poses inside the building (inside `bounds`); vertical fans (the yawing pattern:
// the fan turns about z) or horizontal ones (a plain 2D scan).
std::vector<Fan> fans(bool vertical, std::size_t count,
                      const Bounds2d& bounds = {{0.5, 0.5}, {19.5, 14.5}}) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Fan> out;
  const Vector2d size = bounds.max - bounds.min;
  for (std::size_t f = 0; f < count; ++f) {
    Fan fan;
    fan.origin =
        Vector3d(bounds.min.x() + size.x() * u(rng), bounds.min.y() + size.y() * u(rng), 0.6);
    const double yaw = 2 * std::numbers::pi * u(rng);
    const Vector3d forward(std::cos(yaw), std::sin(yaw), 0.0);
    const Vector3d side = vertical ? Vector3d::UnitZ() : Vector3d(-forward.y(), forward.x(), 0.0);
    fan.across = forward.cross(side).normalized();
    for (int b = 0; b <= 180; ++b) {
      const double a = (b - 90) * std::numbers::pi / 180;
      fan.dirs.push_back((std::cos(a) * forward + std::sin(a) * side).normalized());
    }
    out.push_back(std::move(fan));
  }
  return out;
}

void run_fans(benchmark::State& state, const RayCaster& caster, const std::vector<Fan>& set,
              bool brute) {
  std::size_t f = 0;
  double t = 0.0;
  std::int64_t rays = 0;
  std::int64_t hits = 0;
  for (auto _ : state) {
    const Fan& fan = set[f];
    f = (f + 1) % set.size();
    for (const Vector3d& d : fan.dirs) {
      const auto h = brute ? caster.cast_brute_force(fan.origin, d, 80.0, t)
                           : caster.cast(fan.origin, d, 80.0, t);
      hits += h ? 1 : 0;
      benchmark::DoNotOptimize(h);
      t += 1.0 / 13575.0;  // the beams' times: people walk while the fan sweeps
    }
    rays += static_cast<std::int64_t>(fan.dirs.size());
  }
  state.SetItemsProcessed(rays);
  state.counters["triangles"] = static_cast<double>(caster.triangle_count());
  state.counters["cylinders"] = static_cast<double>(caster.cylinder_count());
  state.counters["hit_fraction"] = rays ? static_cast<double>(hits) / static_cast<double>(rays) : 0;
  state.counters["x_realtime"] =
      benchmark::Counter(static_cast<double>(rays) / 13575.0, benchmark::Counter::kIsRate);
}

void run_cast(benchmark::State& state, bool vertical, bool brute) {
  run_fans(state, bench_caster(), fans(vertical, 512), brute);
}

void BM_CastVerticalFans(benchmark::State& state) { run_cast(state, true, false); }
void BM_CastHorizontalFans(benchmark::State& state) { run_cast(state, false, false); }
void BM_BruteForceVerticalFans(benchmark::State& state) { run_cast(state, true, true); }

// The whole beam model: three casts (centre and footprint edges), noise, intensity.
void BM_BeamModelVerticalFans(benchmark::State& state) {
  const RayCaster& caster = bench_caster();
  const std::vector<Fan> set = fans(true, 512);
  BeamModel model(BeamModelConfig{}, 1);
  std::size_t f = 0;
  double t = 0.0;
  std::int64_t beams = 0;
  for (auto _ : state) {
    const Fan& fan = set[f];
    f = (f + 1) % set.size();
    for (const Vector3d& d : fan.dirs) {
      benchmark::DoNotOptimize(model.measure(caster, fan.origin, d, t, fan.across));
      t += 1.0 / 13575.0;
    }
    beams += static_cast<std::int64_t>(fan.dirs.size());
  }
  state.SetItemsProcessed(beams);
  state.counters["x_realtime"] =
      benchmark::Counter(static_cast<double>(beams) / 13575.0, benchmark::Counter::kIsRate);
}

void BM_BuildOfficeCaster(benchmark::State& state) {
  const World& w = bench_world();
  for (auto _ : state) {
    RayCaster c(w);
    benchmark::DoNotOptimize(c.node_count());
  }
}

// A shipped world (config/worlds), vertical fans from random poses 1 m inside its bounds.
void BM_CastShippedWorld(benchmark::State& state, const char* name) {
  const auto world = load_named_world(name);
  if (!world) {
    state.SkipWithError(world.error().message.c_str());
    return;
  }
  const RayCaster caster(*world);
  const Bounds2d b = world_bounds(*world, -1.0);
  run_fans(state, caster, fans(true, 512, b), false);
}
BENCHMARK_CAPTURE(BM_CastShippedWorld, office, "office");
BENCHMARK_CAPTURE(BM_CastShippedWorld, bakery, "bakery");

BENCHMARK(BM_CastVerticalFans);
BENCHMARK(BM_CastHorizontalFans);
BENCHMARK(BM_BeamModelVerticalFans);
BENCHMARK(BM_BruteForceVerticalFans);
BENCHMARK(BM_BuildOfficeCaster)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace yawscan::sim::world

BENCHMARK_MAIN();
