// The reconstruction loop on the simulated robot (sim/reconstruct_run.hpp) in the `box` room:
// with the paper's planner and with the frontier baseline the robot stops by itself after a few
// scans, every scan stands inside the room and outside the pillar, each registered pose
// is within a centimetre and 0.2 deg of the truth while the odometry drifts, and the run is
// deterministic.
#include "yawscan/sim/reconstruct_run.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "yawscan/sim/world/world_loader.hpp"

namespace yawscan::sim {
namespace {

ReconstructRun run_box(core::reconstruct::Strategy strategy) {
  auto w = world::load_named_world("box");
  if (!w) {
    ADD_FAILURE() << w.error().message;
    return {};
  }
  const world::RayCaster caster(*w);
  core::reconstruct::ReconstructionConfig config;
  config.strategy = strategy;
  config.grid_min = {-2, -2};
  config.grid_max = {6, 5};
  core::reconstruct::Reconstruction loop(config);
  ReconstructRunConfig run;
  run.scan.mount = default_mount();
  return run_reconstruction(caster, loop, run);
}

double yaw(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

void expect_inside_and_registered(const ReconstructRun& r) {
  for (const ScanRecord& s : r.scans) {
    const Eigen::Vector2d p = s.truth.translation().head<2>();
    EXPECT_GT(p.x(), 0.25) << s.step.scan;  // the walls at 0 and 4, 3; the robot's radius 0.3
    EXPECT_LT(p.x(), 3.75) << s.step.scan;
    EXPECT_GT(p.y(), 0.25) << s.step.scan;
    EXPECT_LT(p.y(), 2.75) << s.step.scan;
    // Clear of the pillar's (r 0.15 m) seen side; its far side is unseen until a scan shows it.
    EXPECT_GT((p - Eigen::Vector2d(1.0, 2.3)).norm(), 0.2) << s.step.scan;
    EXPECT_LT((s.registered.translation() - s.truth.translation()).norm(), 0.01) << s.step.scan;
    EXPECT_LT(std::abs(std::remainder(yaw(s.registered) - yaw(s.truth), 2 * std::numbers::pi)),
              0.2 * std::numbers::pi / 180.0)
        << s.step.scan;
  }
}

TEST(ReconstructRun, ThePapersPlannerReconstructsTheBoxRoomAndStops) {
  const ReconstructRun r = run_box(core::reconstruct::Strategy::kPaper);
  EXPECT_TRUE(r.stopped_by_itself);
  EXPECT_GE(r.scans.size(), 3u);
  EXPECT_LE(r.scans.size(), 12u);
  EXPECT_GT(r.path_m, 1.0);
  expect_inside_and_registered(r);
  // The odometry drifted meanwhile: registration, not the odometry, kept the poses.
  const ScanRecord& last = r.scans.back();
  EXPECT_GT((last.odometry.translation() - last.truth.translation()).norm(), 0.02);
  EXPECT_EQ(last.step.stop_reason, core::reconstruct::StopReason::kNoOpenTree);
  EXPECT_EQ(r.stop_reason, core::reconstruct::StopReason::kNoOpenTree);
  // Deterministic: the same run again.
  const ReconstructRun again = run_box(core::reconstruct::Strategy::kPaper);
  ASSERT_EQ(again.scans.size(), r.scans.size());
  EXPECT_TRUE(again.scans.back().registered.isApprox(r.scans.back().registered, 1e-12));
}

TEST(ReconstructRun, TheFrontierBaselineRunsBehindTheSameLoop) {
  const ReconstructRun r = run_box(core::reconstruct::Strategy::kFrontier);
  EXPECT_TRUE(r.stopped_by_itself);
  // One scan maps the whole room's floor: no frontier is left (the 2D baseline's blind spot).
  ASSERT_GE(r.scans.size(), 1u);
  EXPECT_LE(r.scans.size(), 20u);
  EXPECT_EQ(r.stop_reason, core::reconstruct::StopReason::kNoOpenTree);
  expect_inside_and_registered(r);
}

// The hexahedral map and the mobility grid share their cells: the grid reads each hex cell at
// its middle, never at an edge where rounding picks either neighbour.
TEST(ReconstructRun, TheHexMapsCellsAreTheGridsCells) {
  auto w = world::load_named_world("box");
  ASSERT_TRUE(w) << w.error().message;
  const world::RayCaster caster(*w);
  core::reconstruct::ReconstructionConfig config;
  config.grid_min = {-2.03, -1.97};
  config.grid_max = {6, 5};
  config.max_scans = 1;
  core::reconstruct::Reconstruction loop(config);
  ReconstructRunConfig run;
  run.scan.mount = default_mount();
  const ReconstructRun r = run_reconstruction(caster, loop, run);
  ASSERT_EQ(r.scans.size(), 1u);
  const core::reconstruct::HexMap& hex = loop.last_hex_map();
  const core::reconstruct::MotionGrid& grid = loop.grid();
  ASSERT_EQ(hex.cell_m, grid.cell_m());
  const Eigen::Vector2d shift = (hex.origin - grid.origin()) / grid.cell_m();
  EXPECT_NEAR(shift.x(), std::round(shift.x()), 1e-9);
  EXPECT_NEAR(shift.y(), std::round(shift.y()), 1e-9);
  // It covers the grid.
  EXPECT_GE(hex.cell_of(grid.centre(0).x(), grid.centre(0).y()), 0);
  const int last = grid.width() * grid.height() - 1;
  EXPECT_GE(hex.cell_of(grid.centre(last).x(), grid.centre(last).y()), 0);
}

}  // namespace
}  // namespace yawscan::sim
