// Google Benchmark for cloud assembly on one thread: MoveCompensator::project and
// ScanBuilder::add_line on realistic LMS lines (361 beams, 0.5 deg, a line per degree of a drive
// turning at 75 deg/s, a base driving a 0.5 m/s arc at 30 deg/s), against the 20 M points/s target.
#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include "yawscan/core/move_compensation.hpp"
#include "yawscan/core/scan_builder.hpp"

namespace yawscan::core {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr std::size_t kBeams = 361;
constexpr std::int64_t kLinePeriodNs = 13'333'333;  // 75 Hz
constexpr std::size_t kTableLines = 256;

MonoTime at_ns(std::int64_t ns) { return mono_from_ns(1'000'000'000 + ns); }

double drive_at(std::int64_t ns) { return 75 * kDeg * static_cast<double>(ns) * 1e-9; }
StampedPose pose_at(std::int64_t ns) {
  const double omega = 30 * kDeg, r = 0.5 / omega, yaw = omega * static_cast<double>(ns) * 1e-9;
  StampedPose p;
  p.time = at_ns(ns);
  p.rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  p.translation = {r * std::sin(yaw), r * (1.0 - std::cos(yaw)), 0.0};
  return p;
}

ScannerMount mount() {
  ScannerMount m;
  m.drive_in_base =
      Eigen::Translation3d(0.1, 0.0, 0.5) * Eigen::AngleAxisd(0.5 * kDeg, Eigen::Vector3d::UnitX());
  m.lms_in_drive = {0.03, 0.0, 0.1};
  m.range_bias_m = 0.02;
  return m;
}

// The input as the daemon sees it, live: time runs on as long as the benchmark does. The drive's
// 1 kHz history and the base's 100 Hz odometry have their default sizes and are fed up to each
// line's end before it is projected (that feeding is timed too: about 1 %). Ranges: to the walls
// of a 12 x 10 x 3.5 m room, 3 % of the beams without a return, from a table of lines.
class Stream {
 public:
  Stream() : range_(kTableLines), intensity_(kTableLines), time_(kBeams), offset_(kBeams) {
    const ScannerMount m = mount();
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    for (std::size_t i = 0; i < kBeams; ++i) {
      const double phi = static_cast<double>(i) * 0.5 * kDeg;  // the mirror's time to beam i
      offset_[i] = std::llround(phi / (2 * kPi) * static_cast<double>(kLinePeriodNs));
    }
    for (std::size_t l = 0; l < kTableLines; ++l) {
      for (std::size_t i = 0; i < kBeams; ++i) {
        const double phi = static_cast<double>(i) * 0.5 * kDeg;
        const std::int64_t t = start_ns(l) + offset_[i];
        const BeamRay ray = beam_in_base(m, drive_at(t), phi);
        const Eigen::Isometry3d w = pose_at(t).isometry();
        const Eigen::Vector3d o = w * ray.origin, d = w.linear() * ray.direction;
        double hit = std::numeric_limits<double>::infinity();
        for (int axis = 0; axis < 3; ++axis) {
          const double lo = axis == 0 ? -6.0 : axis == 1 ? -5.0 : -0.2;
          const double hi = axis == 0 ? 6.0 : axis == 1 ? 5.0 : 3.3;
          if (d[axis] > 1e-12) hit = std::min(hit, (hi - o[axis]) / d[axis]);
          if (d[axis] < -1e-12) hit = std::min(hit, (lo - o[axis]) / d[axis]);
        }
        range_[l].push_back(u(rng) < 0.03 ? std::numeric_limits<float>::quiet_NaN()
                                          : static_cast<float>(hit + m.range_bias_m));
        intensity_[l].push_back(static_cast<float>(u(rng)));
      }
    }
  }

  // The next line, with the histories fed up to its end.
  LineBeams next() {
    const std::int64_t t0 = start_ns(line_);
    const std::int64_t end = t0 + offset_.back();
    for (; drive_ms_ * 1'000'000 <= end + 1'000'000; ++drive_ms_) {
      drive.add(at_ns(drive_ms_ * 1'000'000), drive_at(drive_ms_ * 1'000'000));
    }
    for (; pose_cs_ * 10'000'000 <= end + 10'000'000; ++pose_cs_) {
      poses.add(pose_at(pose_cs_ * 10'000'000));
    }
    for (std::size_t i = 0; i < kBeams; ++i) time_[i] = at_ns(t0 + offset_[i]);
    const std::size_t l = line_++ % kTableLines;
    return {range_[l], intensity_[l], time_, 0.0, 0.5 * kDeg};
  }

  AngleHistory drive;
  PoseBuffer poses;

 private:
  static std::int64_t start_ns(std::size_t line) {
    return 100'000'000 + static_cast<std::int64_t>(line) * kLinePeriodNs;
  }
  std::vector<std::vector<float>> range_, intensity_;
  std::vector<MonoTime> time_;
  std::vector<std::int64_t> offset_;
  std::size_t line_ = 0;
  std::int64_t drive_ms_ = 0, pose_cs_ = 0;
};

// The daemon's pool: clouds reserved once, handed back as soon as they are finished.
class RecyclingSink : public CloudSink {
 public:
  RecyclingSink() {
    for (auto& c : clouds_) {
      c = std::make_unique<Cloud>();
      c->reserve(kBeams * 400, 400);
      free_.push_back(c.get());
    }
  }
  Cloud* acquire() override {
    if (free_.empty()) return nullptr;
    Cloud* c = free_.back();
    free_.pop_back();
    c->clear();
    return c;
  }
  void finish(Cloud* cloud) override {
    ++finished;
    free_.push_back(cloud);
  }
  void discard(Cloud* cloud) override { free_.push_back(cloud); }
  std::uint64_t finished = 0;

 private:
  std::unique_ptr<Cloud> clouds_[3];
  std::vector<Cloud*> free_;
};

MoveCompensationConfig compensation_config() {
  MoveCompensationConfig c;
  c.mount = mount();
  return c;
}

void BM_ProjectAndAddLine(benchmark::State& state) {
  Stream stream;
  MoveCompensator mc(compensation_config());
  ScanBuilder builder(ScanBuilderConfig{mount(), false});
  RecyclingSink sink;
  std::vector<CloudPoint> out(kBeams);
  std::uint64_t points = 0, not_ok = 0;
  for (auto _ : state) {
    const LineResult r = mc.project(stream.next(), stream.drive, stream.poses, out);
    if (r.status != LineStatus::kOk || r.pose_status != PoseLookup::kInterpolated) ++not_ok;
    builder.add_line(std::span(out).first(r.points), r.drive_mid_rad, r.mid_pose, r.first_pose,
                     sink);
    points += r.points;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(points));
  state.counters["scans"] = static_cast<double>(builder.stats().scans);
  state.counters["not_ok"] = static_cast<double>(not_ok);  // lines: must stay 0
  state.counters["lost"] =
      static_cast<double>(builder.stats().no_cloud_points + builder.stats().full_points);
}
BENCHMARK(BM_ProjectAndAddLine);

void BM_Project(benchmark::State& state) {
  Stream stream;
  MoveCompensator mc(compensation_config());
  std::vector<CloudPoint> out(kBeams);
  std::uint64_t points = 0;
  for (auto _ : state) {
    const LineResult r = mc.project(stream.next(), stream.drive, stream.poses, out);
    benchmark::DoNotOptimize(out.data());
    points += r.points;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(points));
}
BENCHMARK(BM_Project);

void BM_AddLine(benchmark::State& state) {
  Stream stream;
  MoveCompensator mc(compensation_config());
  std::vector<CloudPoint> out(kBeams);
  const LineResult r = mc.project(stream.next(), stream.drive, stream.poses, out);
  ScanBuilder builder(ScanBuilderConfig{mount(), false});
  RecyclingSink sink;
  double angle = 0.0;
  for (auto _ : state) {
    builder.add_line(std::span(out).first(r.points), angle, r.mid_pose, r.first_pose, sink);
    angle += kDeg;
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(r.points));
}
BENCHMARK(BM_AddLine);

}  // namespace
}  // namespace yawscan::core

BENCHMARK_MAIN();
