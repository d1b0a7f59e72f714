// Google Benchmark for the 2D line extractor: extract_lines on a synthetic 720-point virtual scan
// of a cluttered room (walls with a doorway, furniture boxes, round pillars, a run of random
// clutter; fixed seed) and on a 361-point 180 deg fan (a CARMEN-like scan), against the budget of
// line extraction + EKF update <= 1 ms per virtual scan (aim: <= 0.3 ms for the extraction).
// Also fit_line alone on 100 points, and the virtual scan made from a yawing-top 3D scan of a room
// with a machine in it (180 lines of 181 beams: 32,580 points), which precedes them.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "../unit/core/synthetic_room.hpp"
#include "yawscan/core/map2d/line_extraction.hpp"
#include "yawscan/core/map2d/virtual_scan.hpp"

namespace yawscan::core::map2d {
namespace {

using Eigen::Matrix2d;
using Eigen::Vector2d;

constexpr double kPi = std::numbers::pi;

struct Wall {
  Vector2d a, b;
};

void add_box(std::vector<Wall>& w, double cx, double cy, double hx, double hy, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const auto at = [&](double x, double y) {
    return Vector2d(cx + c * x - s * y, cy + s * x + c * y);
  };
  const Vector2d p[4] = {at(-hx, -hy), at(hx, -hy), at(hx, hy), at(-hx, hy)};
  for (int i = 0; i < 4; ++i) w.push_back({p[i], p[(i + 1) % 4]});
}

void add_pillar(std::vector<Wall>& w, double cx, double cy, double radius) {
  constexpr int kSides = 24;
  for (int i = 0; i < kSides; ++i) {
    const double a0 = 2 * kPi * i / kSides, a1 = 2 * kPi * (i + 1) / kSides;
    w.push_back({{cx + radius * std::cos(a0), cy + radius * std::sin(a0)},
                 {cx + radius * std::cos(a1), cy + radius * std::sin(a1)}});
  }
}

// A 10 m x 7 m room (robot at the origin, off-centre), a doorway onto a corridor wall, desks,
// cabinets and two pillars.
std::vector<Wall> cluttered_room() {
  std::vector<Wall> w{{{-4.0, -3.0}, {6.0, -3.0}}, {{6.0, -3.0}, {6.0, 4.0}},
                      {{6.0, 4.0}, {2.0, 4.0}},    {{1.1, 4.0}, {-4.0, 4.0}},
                      {{-4.0, 4.0}, {-4.0, -3.0}}, {{8.0, 6.0}, {-6.0, 6.0}}};
  add_box(w, 3.0, -2.4, 0.8, 0.4, 0.0);    // desk along the south wall
  add_box(w, -3.2, 1.5, 0.35, 0.9, 0.0);   // cabinet on the west wall
  add_box(w, 4.5, 2.5, 0.5, 0.5, 0.4);     // a crate, turned
  add_box(w, -1.0, -1.8, 0.25, 0.2, 0.0);  // a bin
  add_pillar(w, 2.0, 1.0, 0.2);
  add_pillar(w, -2.0, 3.0, 0.15);
  return w;
}

double cast(const std::vector<Wall>& walls, double bearing) {
  const Vector2d d(std::cos(bearing), std::sin(bearing));
  double best = std::numeric_limits<double>::infinity();
  for (const Wall& w : walls) {
    const Vector2d e = w.b - w.a;
    const double den = -d.x() * e.y() + d.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const double t = (-w.a.x() * e.y() + w.a.y() * e.x()) / den;
    const double s = (d.x() * w.a.y() - d.y() * w.a.x()) / den;
    if (t > 1e-9 && s >= 0.0 && s <= 1.0) best = std::min(best, t);
  }
  return best;
}

// Range noise 1.5 cm, bearing 4 mrad, isotropic 1 cm (the virtual scan's defaults).
std::vector<ScanPoint2> make_scan(const std::vector<Wall>& walls, int beams, double first,
                                  double step, bool clutter, std::uint32_t seed) {
  constexpr double kSr = 0.015, kSb = 0.004, kSi = 0.01;
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.5, 3.0);
  std::vector<ScanPoint2> out;
  for (int i = 0; i < beams; ++i) {
    const double b = wrap_angle(first + step * i);
    double range = cast(walls, b);
    if (!std::isfinite(range)) continue;
    // Clutter: people and chairs in front of the walls over two bearing runs.
    if (clutter && ((b > -2.0 && b < -1.8) || (b > 0.9 && b < 1.0))) range = u(rng);
    const double rr = range + kSr * g(rng), bb = b + kSb * g(rng);
    ScanPoint2 p;
    p.p = rr * Vector2d(std::cos(bb), std::sin(bb)) + kSi * Vector2d(g(rng), g(rng));
    const double c = std::cos(b), s = std::sin(b), sb = range * kSb;
    Matrix2d rot;
    rot << c, -s, s, c;
    p.cov = rot * Vector2d(kSr * kSr, sb * sb).asDiagonal() * rot.transpose() +
            Matrix2d::Identity() * kSi * kSi;
    p.bearing = std::atan2(p.p.y(), p.p.x());
    out.push_back(p);
  }
  std::sort(out.begin(), out.end(),
            [](const ScanPoint2& a, const ScanPoint2& b) { return a.bearing < b.bearing; });
  return out;
}

void BM_ExtractLines_Virtual720(benchmark::State& state) {
  const auto pts = make_scan(cluttered_room(), 720, -kPi + kPi / 360, kPi / 360, true, 42);
  std::size_t segments = 0;
  for (auto _ : state) {
    auto segs = extract_lines(pts);
    segments = segs.size();
    benchmark::DoNotOptimize(segs.data());
  }
  state.counters["points"] = static_cast<double>(pts.size());
  state.counters["segments"] = static_cast<double>(segments);
}
BENCHMARK(BM_ExtractLines_Virtual720)->Unit(benchmark::kMicrosecond);

void BM_ExtractLines_Fan361(benchmark::State& state) {
  const auto pts = make_scan(cluttered_room(), 361, -kPi / 2, kPi / 360, true, 43);
  LineExtractionConfig fan;
  fan.circular = false;
  std::size_t segments = 0;
  for (auto _ : state) {
    auto segs = extract_lines(pts, fan);
    segments = segs.size();
    benchmark::DoNotOptimize(segs.data());
  }
  state.counters["points"] = static_cast<double>(pts.size());
  state.counters["segments"] = static_cast<double>(segments);
}
BENCHMARK(BM_ExtractLines_Fan361)->Unit(benchmark::kMicrosecond);

void BM_FitLine_100(benchmark::State& state) {
  const std::vector<Wall> wall{{{3.0, -2.0}, {3.0, 2.0}}};
  const auto pts = make_scan(wall, 100, -0.5, 0.01, false, 44);
  for (auto _ : state) {
    LineFit f = fit_line(pts);
    benchmark::DoNotOptimize(f);
  }
}
BENCHMARK(BM_FitLine_100)->Unit(benchmark::kMicrosecond);

void BM_VirtualScan_YawingTop(benchmark::State& state) {
  test::Scene scene;
  scene.boxes = {test::kTable, test::Box{{2.0, 5.5, 0.0}, {3.0, 6.5, 1.6}}};
  const Cloud cloud =
      test::scan_scene(scene, ScanPattern::kYawingTop, 4.0, 3.0, 0.3, 7, 1'000'000'000, 0.015, 45);
  VirtualScanConfig config;
  config.farthest_min_top_m = state.range(0) != 0 ? 2.0 : 0.0;
  Scan2 scan;
  for (auto _ : state) {
    make_virtual_scan(cloud, config, scan);
    benchmark::DoNotOptimize(scan.points.data());
  }
  state.counters["cloud_points"] = static_cast<double>(cloud.size());
  state.counters["points"] = static_cast<double>(scan.points.size());
}
BENCHMARK(BM_VirtualScan_YawingTop)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace yawscan::core::map2d

BENCHMARK_MAIN();
