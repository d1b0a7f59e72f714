// Google Benchmark for the line-feature EKF SLAM (paper 001 §III) against the "line extraction +
// EKF update <= 1 ms per virtual scan" budget: LineSlam::observe() with a map of 50/100/200
// features and 20 observed segments per scan, predict_to() per odometry sample, and a whole scan
// cycle (70 odometry samples, then one observe()). Synthetic walls, fixed seed.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "yawscan/core/map2d/line_slam.hpp"

namespace yawscan::core::map2d {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kObservations = 20;
constexpr int kOdometrySteps = 70;  // odometry samples between two virtual scans

struct Wall {
  Eigen::Vector2d a, b;
};

// `n` walls 2..5 m long, one per cell of a 6 m grid around the origin (its middle cell left
// free), in 8 directions, with a fixed seed.
std::vector<Wall> make_walls(int n) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int side = static_cast<int>(std::ceil(std::sqrt(n + 1.0))) | 1;  // odd: a middle cell
  std::vector<Wall> walls;
  for (int cell = 0; static_cast<int>(walls.size()) < n; ++cell) {
    const int cx = cell % side - side / 2, cy = cell / side - side / 2;
    if (cx == 0 && cy == 0) continue;
    const double yaw = std::floor(8 * u(rng)) * kPi / 8, half = 1.0 + 1.5 * u(rng);
    const Eigen::Vector2d mid(6.0 * cx + u(rng) - 0.5, 6.0 * cy + u(rng) - 0.5);
    const Eigen::Vector2d d(std::cos(yaw), std::sin(yaw));
    walls.push_back({mid - half * d, mid + half * d});
  }
  return walls;
}

LineSegment observe_wall(const Wall& w, const Pose2& robot, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Pose2 inv = robot.inverse();
  const Eigen::Vector2d p0 = inv.apply(w.a), p1 = inv.apply(w.b);
  const Eigen::Vector2d t = (p1 - p0).normalized();
  Eigen::Vector2d nrm(t.y(), -t.x());
  double r = nrm.dot(p0);
  if (r < 0) {
    nrm = -nrm;
    r = -r;
  }
  LineSegment s;
  s.alpha = std::atan2(nrm.y(), nrm.x()) + 0.002 * n(rng);
  s.r = r + 0.005 * n(rng);
  s.cov << 4e-6, 0.0, 0.0, 2.5e-5;
  s.p0 = p0;
  s.p1 = p1;
  s.points = 60;
  return s;
}

// A SLAM whose map holds all the walls, seen from the origin 20 at a time.
struct Fixture {
  std::vector<Wall> walls;
  LineSlam slam;
  std::mt19937 rng{99};
  std::vector<LineSegment> segs;
  Pose2 odom;
  std::uint64_t scan = 0;
  int next = 0, step = 0;

  explicit Fixture(int features) : walls(make_walls(features)) {
    slam.predict_to(odom);
    for (int first = 0; first < features; first += kObservations) {
      segs.clear();
      for (int k = first; k < std::min(features, first + kObservations); ++k) {
        segs.push_back(observe_wall(walls[static_cast<std::size_t>(k)], odom, rng));
      }
      slam.observe(scan++, {}, segs);
    }
  }
  // The robot drives 0.35 m out and back in small steps (the walls stay in view).
  void predict() {
    const double dir = (step / kOdometrySteps) % 2 == 0 ? 1.0 : -1.0;
    odom = odom * Pose2{dir * 0.005, 0.0, dir * 0.0005};
    ++step;
    slam.predict_to(odom);
  }
  void make_scan() {
    segs.clear();
    for (int k = 0; k < kObservations; ++k) {
      segs.push_back(observe_wall(walls[static_cast<std::size_t>(next)], odom, rng));
      next = (next + 1) % static_cast<int>(walls.size());
    }
  }
};

void BM_Observe(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  std::int64_t matched = 0, observed = 0;
  for (auto _ : state) {
    state.PauseTiming();
    for (int i = 0; i < kOdometrySteps; ++i) f.predict();
    f.make_scan();
    state.ResumeTiming();
    const auto rep = f.slam.observe(f.scan++, {}, f.segs);
    matched += rep.matched;
    observed += rep.observed;
  }
  state.counters["features"] = static_cast<double>(f.slam.map().features.size());
  state.counters["matched_pct"] = 100.0 * static_cast<double>(matched) /
                                  static_cast<double>(std::max<std::int64_t>(1, observed));
}
BENCHMARK(BM_Observe)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);

void BM_PredictTo(benchmark::State& state) {
  Fixture f(100);
  for (auto _ : state) f.predict();
}
BENCHMARK(BM_PredictTo)->Unit(benchmark::kNanosecond);

// A whole virtual scan's SLAM work: 70 odometry samples and one observe() of 20 segments.
void BM_ScanCycle(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    for (int i = 0; i < kOdometrySteps; ++i) f.predict();
    state.PauseTiming();
    f.make_scan();
    state.ResumeTiming();
    benchmark::DoNotOptimize(f.slam.observe(f.scan++, {}, f.segs));
  }
}
BENCHMARK(BM_ScanCycle)->Arg(100)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace yawscan::core::map2d

BENCHMARK_MAIN();
