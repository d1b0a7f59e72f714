// Google Benchmark for registration (core/registration/) on one thread: two stop-and-scan yawing
// scans of the office (360 lines x 181 beams, ~65k points each) 1 m and 12 deg apart, the reading's
// odometry off by 8 cm, 5 cm and 2 deg. Point selection, model preparation (KD-tree + normals),
// and the registration itself, modified and plain; the counters give the remaining error.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <numbers>
#include <vector>

#include "yawscan/core/reconstruct/hex_map.hpp"
#include "yawscan/core/reconstruct/motion_grid.hpp"
#include "yawscan/core/reconstruct/next_position.hpp"
#include "yawscan/core/registration/icp.hpp"
#include "yawscan/core/registration/point_selection.hpp"
#include "yawscan/sim/static_scan.hpp"
#include "yawscan/sim/world/world_loader.hpp"

namespace yawscan::core::registration {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Isometry3d planar(double x, double y, double yaw_deg) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, 0.0);
  return t;
}

struct Fixture {
  Cloud model, reading;
  Eigen::Isometry3d truth, guess;  // reading -> model
  std::vector<std::uint32_t> selected;
};

const Fixture& fixture() {
  static Fixture f = [] {
    Fixture x;
    auto world = sim::world::load_named_world("office");
    if (!world) std::abort();
    const sim::world::RayCaster caster(*world);
    sim::StaticScanConfig config;
    config.mount = sim::default_mount();
    const Eigen::Isometry3d a = planar(3.5, 7.6, 0.0), b = planar(4.5, 7.75, 12.0);
    sim::world::BeamModel beams_a({}, 3), beams_b({}, 4);
    x.model = sim::static_scan(caster, beams_a, config, a).cloud;
    x.reading = sim::static_scan(caster, beams_b, config, b).cloud;
    x.truth = Eigen::Isometry3d::Identity();  // both clouds are in the world frame
    x.guess = b * planar(0.08, -0.05, 2.0) * b.inverse();
    select_points(world_points(x.reading), b.translation().cast<float>(), Eigen::Vector3f::UnitZ(),
                  {.sampling_ratio = 2.0}, x.selected);
    return x;
  }();
  return f;
}

void BM_SelectPoints(benchmark::State& state) {
  const Fixture& f = fixture();
  std::vector<std::uint32_t> out;
  out.reserve(f.reading.size());
  PointSelectionConfig config;
  config.sampling_ratio = double(state.range(0));
  PointSelectionStats stats;
  for (auto _ : state) {
    stats = select_points(world_points(f.reading), f.reading.origin.translation.cast<float>(),
                          Eigen::Vector3f::UnitZ(), config, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["points"] = double(f.reading.size());
  state.counters["kept"] = double(stats.kept);
}
BENCHMARK(BM_SelectPoints)->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond);

// set_model: the packed copy and the KD-tree (plain) plus the normals (modified).
void BM_SetModel(benchmark::State& state) {
  const Fixture& f = fixture();
  IcpConfig config;
  config.mode = state.range(0) ? IcpMode::kModified : IcpMode::kPlain;
  for (auto _ : state) {
    Icp icp(config);
    icp.set_model(world_points(f.model));
    benchmark::DoNotOptimize(icp.model_size());
  }
  state.counters["points"] = double(f.model.size());
  state.SetLabel(state.range(0) ? "tree + normals" : "tree");
}
BENCHMARK(BM_SetModel)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// align() against a prepared model with the reading's points selected at n_sd = range(1) and
// thinned to range(2) cm cubes; range(0): 0 plain, 1 modified (SVD update), 2 modified with the
// point-to-plane update (the reconstruction loop's); range(3): the size gate's first floor in cm
// (20, the default, halving to 5 at each convergence; 5: at 5 cm from the start, as before
// 2026-12-18); the counters: iterations, error (mm, deg).
void BM_Align(benchmark::State& state) {
  const Fixture& f = fixture();
  IcpConfig config;
  config.mode = state.range(0) ? IcpMode::kModified : IcpMode::kPlain;
  if (state.range(0) == 2) config.update = IcpUpdate::kPlane;
  config.start_gate_m = double(state.range(3)) / 100.0;
  Icp icp(config);
  icp.set_model(world_points(f.model));
  const Eigen::Vector3d pivot = f.reading.origin.translation;
  std::vector<std::uint32_t> selected;
  PointSelectionConfig selection;
  selection.sampling_ratio = double(state.range(1));
  selection.voxel_m = double(state.range(2)) / 100.0;
  select_points(world_points(f.reading), pivot.cast<float>(), Eigen::Vector3f::UnitZ(), selection,
                selected);
  IcpResult r;
  for (auto _ : state) {
    r = icp.align(world_points(f.reading), selected, f.guess, {}, pivot);
    benchmark::DoNotOptimize(r.rmse_m);
  }
  const Eigen::Isometry3d err = f.truth.inverse() * r.transform;
  state.counters["iterations"] = r.iterations;
  state.counters["selected"] = double(selected.size());
  state.counters["err_mm"] = 1e3 * err.translation().norm();
  state.counters["err_deg"] = Eigen::AngleAxisd(err.linear()).angle() / kDeg;
  state.SetLabel(state.range(0) == 2 ? "modified, plane" : state.range(0) ? "modified" : "plain");
}
BENCHMARK(BM_Align)
    ->Args({1, 2, 0, 20})
    ->Args({1, 2, 0, 5})
    ->Args({2, 2, 0, 20})
    ->Args({2, 2, 0, 5})
    ->Args({0, 2, 0, 20})
    ->Args({1, 4, 0, 20})
    ->Args({1, 2, 10, 20})
    ->Args({1, 4, 20, 20})
    ->Args({1, 4, 20, 5})
    ->Args({2, 4, 20, 20})
    ->Args({2, 4, 20, 5})
    ->Args({1, 8, 20, 20})
    ->Args({0, 4, 20, 20})
    ->Unit(benchmark::kMillisecond);

// The layered hexahedral map of one scan over 40 x 40 m at 10 cm cells (401 x 401 x 6 voxels):
// counts, beam traversal, states, motion, and HAC/CAC/S for every range(0)-th cell.
void BM_HexMap(benchmark::State& state) {
  const Fixture& f = fixture();
  reconstruct::HexMapConfig config;
  config.candidate_stride = int(state.range(0));
  const Eigen::Isometry3d drive = f.model.origin.isometry() * f.model.mount.drive_in_base;
  reconstruct::HexMap m;
  for (auto _ : state) {
    m = reconstruct::build_hex_map(world_points(f.model), drive.translation(), config);
    benchmark::DoNotOptimize(m.coverage.data());
  }
  std::size_t movable = 0;
  for (auto v : m.motion) movable += v != reconstruct::Motion::kImmovable;
  state.counters["cells"] = double(m.size) * m.size;
  state.counters["candidates"] =
      double(movable) / double(config.candidate_stride * config.candidate_stride);
}
BENCHMARK(BM_HexMap)->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond);

// Planning one next position over 40 x 40 m at 10 cm (issue 9's <= 100 ms): the accumulated map
// of two registered scans classified and scored from where the robot stands (map(): states,
// motion, HAC/CAC/S on every range(0)-th cell), then the topological map's node and eq. 4's
// choice, then the A* path to it on the mobility grid.
void BM_PlanNext(benchmark::State& state) {
  const Fixture& f = fixture();
  reconstruct::HexMapConfig config;
  config.candidate_stride = int(state.range(0));
  const Eigen::Isometry3d model_drive = f.model.origin.isometry() * f.model.mount.drive_in_base;
  const Eigen::Isometry3d drive = f.reading.origin.isometry() * f.reading.mount.drive_in_base;
  reconstruct::HexMapAccumulator acc(drive.translation().head<2>(), config);
  acc.add(world_points(f.model), model_drive.translation());
  acc.add(world_points(f.reading), drive.translation());
  const reconstruct::HexMap first = acc.map(model_drive.translation());
  reconstruct::MotionGrid grid(drive.translation().head<2>() - Eigen::Vector2d(20, 20),
                               drive.translation().head<2>() + Eigen::Vector2d(20, 20), 0.1);
  grid.merge(first);
  std::size_t waypoints = 0;
  for (auto _ : state) {
    const reconstruct::HexMap m = acc.map(drive.translation());
    reconstruct::TopologicalMap topology;
    topology.add_scan(first);
    topology.add_scan(m);
    // Equation 3's range cost by the path the robot would drive, as the loop plans.
    const Eigen::Vector2d here = drive.translation().head<2>();
    const std::vector<float> field = grid.distances(here);
    const reconstruct::Travel travel = [&](const Eigen::Vector2d& p) {
      return grid.travel(field, p, reconstruct::PathConfig{}.goal_tolerance_m);
    };
    const reconstruct::Plan plan = topology.next(m, travel);
    const auto path = grid.path(here, plan.target);
    waypoints = path ? path->size() : 0;
    benchmark::DoNotOptimize(plan.target.data());
  }
  state.counters["waypoints"] = double(waypoints);
}
BENCHMARK(BM_PlanNext)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace yawscan::core::registration

BENCHMARK_MAIN();
