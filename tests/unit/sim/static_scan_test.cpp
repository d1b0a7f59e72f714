// Stop-and-scan clouds from a world (sim/static_scan.hpp): the points are where the rays hit,
// consistent between the sensor and world frames, the people are flagged; and the modified ICP
// registers two office scans taken 1 m apart from a wrong odometry guess to within 1 cm and
// 0.1 deg (issue 9's simulator figure), and the loop's registration two scans 5.9 m apart along a
// corridor.
#include "yawscan/sim/static_scan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "yawscan/core/dynamic_mask.hpp"
#include "yawscan/core/reconstruct/reconstruction.hpp"
#include "yawscan/core/registration/scan_pair.hpp"
#include "yawscan/sim/world/world_loader.hpp"

namespace yawscan::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Isometry3d planar(double x, double y, double yaw_deg) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, 0.0);
  return t;
}

class OfficeScans : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto w = world::load_named_world("office");
    ASSERT_TRUE(w) << w.error().message;
    caster_ = new world::RayCaster(*w);
  }
  static void TearDownTestSuite() {
    delete caster_;
    caster_ = nullptr;
  }
  StaticScan scan(const Eigen::Isometry3d& pose, std::uint32_t seed, double time_s = 0.0) {
    world::BeamModel beams({}, seed);
    StaticScanConfig config;
    config.mount = default_mount();
    config.time_s = time_s;
    return static_scan(*caster_, beams, config, pose);
  }
  static world::RayCaster* caster_;
};
world::RayCaster* OfficeScans::caster_ = nullptr;

TEST_F(OfficeScans, PointsAreConsistentInBothFramesAndOnTheWorldsSurfaces) {
  const Eigen::Isometry3d pose = planar(3.5, 7.6, 30.0);
  const StaticScan s = scan(pose, 1);
  ASSERT_GT(s.cloud.size(), 50000u);  // 360 x 181 beams, indoors nearly all return
  ASSERT_EQ(s.dynamic.size(), s.cloud.size());
  EXPECT_EQ(s.cloud.track.size(), 360u);
  const Eigen::Isometry3d drive = pose * s.cloud.mount.drive_in_base;
  std::size_t checked = 0, on_surface = 0;
  for (std::size_t i = 0; i < s.cloud.size(); i += 97) {
    const Eigen::Vector3d sensor(s.cloud.sx[i], s.cloud.sy[i], s.cloud.sz[i]);
    const Eigen::Vector3d world(s.cloud.x[i], s.cloud.y[i], s.cloud.z[i]);
    EXPECT_LT((drive * sensor - world).norm(), 1e-4) << i;
    // Noise-free, the same beam lands on a surface within a few sigma of the noisy range.
    const core::BeamRay ray =
        core::beam_in_base(s.cloud.mount, s.cloud.theta_rad[i], s.cloud.phi_rad[i]);
    const auto hit = caster_->cast(pose * ray.origin, pose.linear() * ray.direction, 80.0, 0.0);
    ASSERT_TRUE(hit);
    ++checked;
    on_surface += std::abs(hit->range_m - double(s.cloud.range_m[i])) < 0.06;  // 10 mm noise
  }
  // The rest are mixed pixels at edges: between two surfaces.
  EXPECT_GT(double(on_surface), 0.97 * double(checked));
}

// A scan made while moving: each line cast from its own pose, which is its track pose; the
// origin is the middle line's; standing still it is the static scan.
TEST_F(OfficeScans, AMovingScansLinesAreCastFromTheirOwnPoses) {
  StaticScanConfig config;
  config.mount = default_mount();
  std::vector<Eigen::Isometry3d> poses;
  for (int l = 0; l < config.lines; ++l) poses.push_back(planar(3.0 + 0.004 * l, 7.6, 0.1 * l));
  world::BeamModel beams({}, 3);
  const StaticScan s = moving_scan(*caster_, beams, config, poses);
  ASSERT_GT(s.cloud.size(), 50000u);
  ASSERT_EQ(s.cloud.track.size(), poses.size());
  // The origin: the middle line's pose and time.
  EXPECT_LT((s.cloud.origin.translation - poses[180].translation()).norm(), 1e-12);
  EXPECT_NEAR(core::to_seconds(s.cloud.origin.time - s.cloud.track.front().time),
              180 * config.line_period_s, 1e-6);
  for (std::size_t i = 0; i < s.cloud.size(); i += 101) {
    const std::uint32_t l = s.cloud.line[i];
    EXPECT_LT((s.cloud.track[l].translation - poses[l].translation()).norm(), 1e-12);
    const Eigen::Vector3d sensor(s.cloud.sx[i], s.cloud.sy[i], s.cloud.sz[i]);
    const Eigen::Vector3d world(s.cloud.x[i], s.cloud.y[i], s.cloud.z[i]);
    EXPECT_LT((poses[l] * s.cloud.mount.drive_in_base * sensor - world).norm(), 1e-4) << i;
  }
  // Standing still, the same beams and noise give the static scan.
  world::BeamModel a({}, 5), b({}, 5);
  const Eigen::Isometry3d still = planar(3.5, 7.6, 30.0);
  const StaticScan m = moving_scan(
      *caster_, a, config, std::vector<Eigen::Isometry3d>(std::size_t(config.lines), still));
  const StaticScan st = static_scan(*caster_, b, config, still);
  ASSERT_EQ(m.cloud.size(), st.cloud.size());
  for (std::size_t i = 0; i < m.cloud.size(); i += 53) EXPECT_EQ(m.cloud.x[i], st.cloud.x[i]);
}

TEST_F(OfficeScans, FlagsThePeoplesPoints) {
  // At t = 0 the S2 walker starts at (7.7, 1.2); a scan from (7.7, 3.0) sees it walk.
  const StaticScan s = scan(planar(7.7, 3.0, 0.0), 2);
  const auto& world = caster_->world();
  std::size_t people = 0, near_person = 0;
  for (std::size_t i = 0; i < s.cloud.size(); ++i) {
    if (!s.dynamic[i]) continue;
    ++people;
    double nearest = 1e9;
    for (std::size_t k = 0; k < world.people.size(); ++k) {
      const Eigen::Vector2d at = world.person_at(k, double(s.cloud.time_ns[i]) * 1e-9);
      nearest = std::min(
          nearest,
          Eigen::Vector2d(double(s.cloud.x[i]) - at.x(), double(s.cloud.y[i]) - at.y()).norm());
    }
    near_person += nearest < 0.5;
  }
  // Mixed pixels between a person and the wall behind keep the flag of their centre ray.
  EXPECT_GT(double(near_person), 0.95 * double(people));
  EXPECT_GT(people, 100u);
}

TEST_F(OfficeScans, ModifiedIcpRegistersTwoScansToACentimetreAndATenthOfADegree) {
  const Eigen::Isometry3d a = planar(3.5, 7.6, 0.0), b = planar(4.5, 7.75, 12.0);
  const StaticScan ref = scan(a, 3), reading = scan(b, 4);
  // The odometry's error: 8 cm, 5 cm, 2 deg, on the reading's stored pose.
  StaticScan off = reading;
  const Eigen::Isometry3d odo_error = planar(0.08, -0.05, 2.0);
  const Eigen::Isometry3f move = (b * odo_error * b.inverse()).cast<float>();
  for (std::size_t i = 0; i < off.cloud.size(); ++i) {
    const Eigen::Vector3f p =
        move * Eigen::Vector3f(off.cloud.x[i], off.cloud.y[i], off.cloud.z[i]);
    off.cloud.x[i] = p.x();
    off.cloud.y[i] = p.y();
    off.cloud.z[i] = p.z();
  }
  const Eigen::Isometry3d odo = b * odo_error;
  off.cloud.origin.translation = odo.translation();
  off.cloud.origin.rotation = Eigen::Quaterniond(odo.linear());
  for (auto mode : {core::registration::IcpMode::kModified, core::registration::IcpMode::kPlain}) {
    core::registration::PairConfig config;
    config.icp.mode = mode;
    const auto r = core::registration::register_pair(ref.cloud, off.cloud, config);
    const Eigen::Isometry3d err = b.inverse() * r.reading_pose;
    SCOPED_TRACE(mode == core::registration::IcpMode::kPlain ? "plain" : "modified");
    EXPECT_TRUE(r.icp.converged);
    EXPECT_TRUE(r.intensity_used);
    if (mode == core::registration::IcpMode::kModified) {
      EXPECT_LT(err.translation().norm(), 0.01);
      EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle(), 0.1 * kDeg);
    }
    std::printf("%s: error %.2f mm %.4f deg, %d iterations, rmse %.1f mm\n",
                mode == core::registration::IcpMode::kPlain ? "plain" : "modified",
                1e3 * err.translation().norm(), Eigen::AngleAxisd(err.linear()).angle() / kDeg,
                r.icp.iterations, 1e3 * r.icp.rmse_m);
  }
}

// Two scans 5.9 m apart along the office's start corridor (the reconstruction loop's first hop),
// the reading's odometry 12 cm long. The walls fit at any shift along the corridor; a few pairs
// (door frames, the corridor's end) fix its length, and they lie 12 cm off. The loop's
// registration finds it — the point-to-plane update, the gate's floor from 20 cm down: 4.5 mm and
// 0.067 deg here — and so does every variant but the paper's SVD update with the size gate at its
// last floor (5 cm) from the start (67.5 mm since points without a side pair only where both
// scanners see them from the same half-space, session 20; 4.0 mm before). (Until the ceiling
// ended at the building, 2026-12-25, the SVD with normals by the thickness ratio alone stayed
// 12 cm off, where the odometry left it; the noise's test, IcpConfig::plane_noise_m, is tested on
// its own in Icp.NoisyPlanesHaveNormalsForTheSameSideGate.) Prints all.
TEST_F(OfficeScans, TheLoopsRegistrationFindsACorridorsLength) {
  const Eigen::Isometry3d a = planar(1.5, 7.6, 0.0), b = planar(7.21, 6.79, -19.28);
  const StaticScan ref = scan(a, 5), reading = scan(b, 6);
  const Eigen::Isometry3d odo = planar(7.33, 6.79, -19.28);  // 12 cm long along the corridor
  const core::Cloud off = core::reconstruct::transformed(reading.cloud, odo * b.inverse());
  using core::registration::IcpUpdate;
  struct Run {
    const char* name;
    IcpUpdate update;
    bool annealed;
    bool ratio_only;
    core::registration::PairResult result;
  };
  Run runs[] = {{"svd, 5 cm floor, by the ratio", IcpUpdate::kSvd, false, true, {}},
                {"plane, 20 cm floor down, by the ratio", IcpUpdate::kPlane, true, true, {}},
                {"svd, 5 cm floor", IcpUpdate::kSvd, false, false, {}},
                {"svd, 20 cm floor down", IcpUpdate::kSvd, true, false, {}},
                {"plane, 5 cm floor", IcpUpdate::kPlane, false, false, {}},
                {"plane, 20 cm floor down (the loop's)", IcpUpdate::kPlane, true, false, {}}};
  for (Run& run : runs) {
    core::registration::PairConfig config = core::reconstruct::loop_registration();
    config.bounds.horizontal_m = 0.35;  // tighter than the loop's 0.2 + 0.05 x 5.8 m
    config.icp.update = run.update;
    if (!run.annealed) config.icp.start_gate_m = config.icp.min_gate_m;
    if (run.ratio_only) config.icp.plane_noise_m = 0.0;
    run.result = core::registration::register_pair(ref.cloud, off, config);
    const Eigen::Isometry3d err = b.inverse() * run.result.reading_pose;
    std::printf("%-38s %5.1f mm %.3f deg, %3d iterations\n", run.name,
                1e3 * err.translation().norm(), Eigen::AngleAxisd(err.linear()).angle() / kDeg,
                run.result.icp.iterations);
  }
  const auto error_m = [&](const Run& run) {
    return (b.inverse() * run.result.reading_pose).translation().norm();
  };
  // All but the paper's SVD step with the 5 cm floor from the start (printed).
  for (const Run& run : runs) {
    if (run.update == IcpUpdate::kPlane || run.annealed || run.ratio_only) {
      EXPECT_LT(error_m(run), 0.01) << run.name;
    }
  }
  const Run& loop = runs[5];
  EXPECT_TRUE(loop.result.icp.converged);
  EXPECT_LT(error_m(loop), 0.01);
  EXPECT_LT(Eigen::AngleAxisd((b.inverse() * loop.result.reading_pose).linear()).angle(),
            0.15 * kDeg);
}

// Paper 000 §6.1's horizontal mask against the simulator's people (their points are known): scans
// from three places while a walker passes, at the LMS's 75 lines a second. Prints the fractions of
// mover points removed and of static points wrongly removed for each mask width (BENCHMARKS.md).
TEST_F(OfficeScans, TheHorizontalMaskRemovesMoversAndKeepsTheScene) {
  struct Place {
    Eigen::Isometry3d pose;
    double time_s;
  };
  const Place places[] = {{planar(7.7, 3.0, 0.0), 0.0},     // S2's walker round the table
                          {planar(9.0, 7.6, 0.0), 22.0},    // the corridor's, at 1.4 m/s
                          {planar(3.0, 10.5, 90.0), 4.0}};  // N1's
  std::vector<StaticScan> scans;
  for (std::size_t k = 0; k < std::size(places); ++k) {
    world::BeamModel beams({}, 10 + std::uint32_t(k));
    StaticScanConfig config;
    config.mount = default_mount();
    config.time_s = places[k].time_s;
    scans.push_back(static_scan(*caster_, beams, config, places[k].pose));
  }
  std::vector<std::int32_t> grid;
  std::vector<std::uint8_t> masked;
  std::vector<double> removed_by_width;
  for (int width : {1, 2, 3, 5, 8, 12}) {
    std::size_t movers = 0, movers_removed = 0, statics = 0, statics_removed = 0;
    for (const StaticScan& s : scans) {
      core::DynamicMaskConfig config;
      config.max_width_lines = width;
      core::mask_dynamic(s.cloud, config, grid, masked);
      for (std::size_t i = 0; i < s.cloud.size(); ++i) {
        (s.dynamic[i] ? movers : statics) += 1;
        if (masked[i]) (s.dynamic[i] ? movers_removed : statics_removed) += 1;
      }
    }
    ASSERT_GT(movers, 200u);
    const double removed = double(movers_removed) / double(movers);
    const double lost = double(statics_removed) / double(statics);
    std::printf("mask width %2d lines: movers removed %.3f (%zu of %zu), static removed %.4f\n",
                width, removed, movers_removed, movers, lost);
    removed_by_width.push_back(removed);
    EXPECT_LT(lost, 0.02) << width;
  }
  // At 75 lines a second a walker stays in view for many lines (7-15 at 3 m), so the narrow
  // mask catches only the edges of their band (docs/registration.md); wider masks catch more.
  EXPECT_GT(removed_by_width.front(), 0.0);
  EXPECT_GT(removed_by_width.back(), 2.0 * removed_by_width[2]);
}

}  // namespace
}  // namespace yawscan::sim
