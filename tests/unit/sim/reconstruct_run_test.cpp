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
  ReconstructRunConfig run;
  match_scan(config.hex_map, run.scan);
  core::reconstruct::Reconstruction loop(config);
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

// After the robot's first scan a person walks towards it along its first leg, from behind the
// wall where the scan did not see them, and back and forth along it: the base's sonar stops the
// robot, which waits and plans round them, and the person never stands in its way while it
// drives; with no sonar the robot drives into them. The same first plan either way.
ReconstructRun run_box_crossed(int sonars, const std::vector<Eigen::Vector2d>& leg) {
  auto w = world::load_named_world("box");
  if (!w) {
    ADD_FAILURE() << w.error().message;
    return {};
  }
  ReconstructRunConfig run;
  run.base.sonars = sonars;
  const Eigen::Vector2d a = leg[0], b = leg[1], along = (b - a).normalized();
  world::Person p;
  p.path = {b + 1.2 * along, a + 0.3 * (b - a)};  // from beyond the wall to a third of the way
  p.speed_m_s = 0.3;
  p.start_s = scan_duration_s(run.scan);
  w->people.push_back(p);
  const world::RayCaster caster(*w);
  core::reconstruct::ReconstructionConfig config;
  config.grid_min = {-2, -2};
  config.grid_max = {6, 5};
  match_scan(config.hex_map, run.scan);
  core::reconstruct::Reconstruction loop(config);
  return run_reconstruction(caster, loop, run);
}

TEST(ReconstructRun, TheSonarStopsTheRobotForAPersonInItsWay) {
  const ReconstructRun plain = run_box(core::reconstruct::Strategy::kPaper);
  ASSERT_GE(plain.scans.size(), 2u);
  const std::vector<Eigen::Vector2d> leg = plain.scans[0].step.path;
  ASSERT_GE(leg.size(), 2u);
  const ReconstructRun with = run_box_crossed(8, leg), without = run_box_crossed(0, leg);
  ASSERT_GE(with.scans.size(), 2u);
  EXPECT_EQ(with.scans[0].step.path, leg);
  EXPECT_GE(with.sonar_stops, 1);
  EXPECT_GT(with.blocked_s, 0.0);
  EXPECT_EQ(without.sonar_stops, 0);
  EXPECT_GT(with.closest_person_m, 0.25 + 0.3);  // their radius and the robot's
  EXPECT_LT(without.closest_person_m, 0.25 + 0.3);
  EXPECT_TRUE(with.stopped_by_itself);
  expect_inside_and_registered(with);
}

// The loop's scans: the LMS's fan at 0.5 deg, interlaced over two mirror revolutions (37.5 lines
// per second), a line every 0.5 deg of the drive; the hexahedral map expects their density.
TEST(ReconstructRun, TheLoopScansAtHalfADegreeAtTheInterlacedRate) {
  EXPECT_DOUBLE_EQ(lms_line_period_s(181), 1.0 / 75.0);
  EXPECT_DOUBLE_EQ(lms_line_period_s(361), 2.0 / 75.0);
  const StaticScanConfig scan = reconstruction_scan();
  EXPECT_EQ(scan.lines, 720);
  EXPECT_EQ(scan.beams, 361);
  EXPECT_DOUBLE_EQ(scan.line_period_s, 2.0 / 75.0);
  EXPECT_NEAR(scan_duration_s(scan), 19.2, 1e-9);
  core::reconstruct::HexMapConfig hex;
  match_scan(hex, scan);
  EXPECT_NEAR(hex.line_step_rad, 0.5 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(hex.beam_step_rad, 0.5 * std::numbers::pi / 180.0, 1e-12);

  // In the box room: neighbouring beams 0.5 deg apart, the last line 719 periods after the first.
  auto w = world::load_named_world("box");
  ASSERT_TRUE(w) << w.error().message;
  const world::RayCaster caster(*w);
  world::BeamModel beams({}, 1);
  const Eigen::Isometry3d at(Eigen::Translation3d(2.0, 1.5, w->floor_z({2.0, 1.5})));
  const StaticScan s = static_scan(caster, beams, scan, at);
  const core::Cloud& c = s.cloud;
  ASSERT_GT(c.size(), 200000u);
  std::uint32_t last_line = 0;
  for (std::size_t i = 0; i < c.size(); ++i) last_line = std::max(last_line, c.line[i]);
  EXPECT_EQ(last_line, 719u);
  std::size_t neighbours = 0;
  for (std::size_t i = 1; i < c.size() && neighbours < 100; ++i) {
    if (c.line[i] != c.line[i - 1] || c.beam[i] != c.beam[i - 1] + 1) continue;
    EXPECT_NEAR(c.phi_rad[i] - c.phi_rad[i - 1], 0.5 * std::numbers::pi / 180.0, 1e-6);
    ++neighbours;
  }
  EXPECT_EQ(neighbours, 100u);
  EXPECT_NEAR(core::to_seconds(c.track.back().time - c.track.front().time), 719 * 2.0 / 75.0, 1e-6);
}

// The office's first hop, along the start corridor, with and without the scans made on the way.
ReconstructRun office_hop(bool scan_while_driving) {
  auto w = world::load_named_world("office");
  if (!w) {
    ADD_FAILURE() << w.error().message;
    return {};
  }
  const world::RayCaster caster(*w);
  core::reconstruct::ReconstructionConfig config;
  span_walls(config, *w);
  config.max_scans = 2;
  ReconstructRunConfig run;
  run.scan_while_driving = scan_while_driving;
  match_scan(config.hex_map, run.scan);
  core::reconstruct::Reconstruction loop(config);
  return run_reconstruction(caster, loop, run);
}

// On the way the turning scanner's scans register against the first one, each accepted one
// within a few centimetres of the truth, and the next stop's guess (the odometry chained from
// the last of them) starts far closer to the truth than the odometry since the first scan.
TEST(ReconstructRun, TheScansMadeOnTheWayCorrectTheOdometrysDrift) {
  const ReconstructRun with = office_hop(true), without = office_hop(false);
  ASSERT_EQ(with.scans.size(), 2u);
  ASSERT_EQ(without.scans.size(), 2u);
  EXPECT_EQ(without.drive_scans, 0);
  EXPECT_TRUE(without.localisations.empty());
  EXPECT_GE(with.drive_scans, 2);
  ASSERT_FALSE(with.localisations.empty());
  int accepted = 0;
  for (const LocalisationRecord& l : with.localisations) {
    if (!l.localisation.registered) continue;
    ++accepted;
    EXPECT_LT((l.localisation.pose.translation() - l.truth.translation()).head<2>().norm(), 0.03);
    EXPECT_LT(
        std::abs(std::remainder(yaw(l.localisation.pose) - yaw(l.truth), 2 * std::numbers::pi)),
        0.3 * std::numbers::pi / 180.0);
  }
  EXPECT_GE(accepted, 1);
  const auto guess_error = [](const ReconstructRun& r) {
    return (r.scans[1].step.guess.translation() - r.scans[1].truth.translation()).head<2>().norm();
  };
  // The same first plan: the second stop differs only by how the robot was steered.
  EXPECT_GT(with.scans[0].step.path.size(), 1u);
  EXPECT_EQ(with.scans[0].step.path, without.scans[0].step.path);
  EXPECT_LT(guess_error(with), 0.5 * guess_error(without))
      << guess_error(with) << " " << guess_error(without);
  EXPECT_LT(guess_error(with), 0.05);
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
  run.scan.lines = 360;  // the cells alone: a 1 deg scan will do
  run.scan.beams = 181;
  run.scan.line_period_s = lms_line_period_s(181);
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
