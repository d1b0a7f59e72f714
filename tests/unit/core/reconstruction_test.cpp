// The reconstruction loop's registration bounds (core/reconstruct/reconstruction.hpp): they grow
// with the path driven and the drift between the anchor and the references, and a registered pose
// further from the odometry's guess than they allow is refused; a refused scan is no reference for
// the next; a long path is driven a leg at a time; a scan made on the way, once registered, is
// where the next guess chains from, and a reference for a stop refused on new ground (or fitted on
// few pairs there); the robot
// plans round what the sonar saw in its way, or gives the target up. The loop
// itself runs on the simulated robot:
// tests/unit/sim/reconstruct_run_test.cpp.
#include "yawscan/core/reconstruct/reconstruction.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "synthetic_room.hpp"

namespace yawscan::core::reconstruct {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Isometry3d planar(double x, double y, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, 0.3);
  return t;
}

TEST(ReconstructionBounds, GrowPerMetreOfThePathDriven) {
  const registration::OdometryBounds base{0.2, 0.03, 5 * kDeg, 2 * kDeg};
  const registration::OdometryBounds per_m{0.05, 0.01, 1 * kDeg, 0.5 * kDeg};
  const registration::OdometryBounds none = grown_bounds(base, per_m, 0.0);
  EXPECT_DOUBLE_EQ(none.horizontal_m, 0.2);
  EXPECT_DOUBLE_EQ(none.yaw_rad, 5 * kDeg);
  const registration::OdometryBounds b = grown_bounds(base, per_m, 10.0);
  EXPECT_DOUBLE_EQ(b.horizontal_m, 0.7);
  EXPECT_DOUBLE_EQ(b.vertical_m, 0.13);
  EXPECT_NEAR(b.yaw_rad, 15 * kDeg, 1e-12);
  EXPECT_NEAR(b.tilt_rad, 7 * kDeg, 1e-12);
}

TEST(ReconstructionBounds, ARegistrationFurtherThanTheyAllowIsRefused) {
  const registration::OdometryBounds coarse{0.5, 0.03, 8 * kDeg, 2 * kDeg};
  const registration::OdometryBounds fine{0.05, 0.02, 1 * kDeg, 0.5 * kDeg};
  const Eigen::Isometry3d guess = planar(4.0, 2.0, 30 * kDeg);
  EXPECT_TRUE(allowed_by(coarse, fine, guess, guess));
  // Within both passes together: 0.54 m and 8.9 deg.
  EXPECT_TRUE(allowed_by(coarse, fine, guess, planar(4.0 + 0.54, 2.0, 38.9 * kDeg)));
  EXPECT_TRUE(allowed_by(coarse, fine, guess, planar(4.0, 2.0 - 0.54, 21.1 * kDeg)));
  // A slide along a corridor, a turn too far either way.
  EXPECT_FALSE(allowed_by(coarse, fine, guess, planar(4.0 + 0.56, 2.0, 30 * kDeg)));
  EXPECT_FALSE(allowed_by(coarse, fine, guess, planar(4.0, 2.0, 39.1 * kDeg)));
  EXPECT_FALSE(allowed_by(coarse, fine, guess, planar(4.0, 2.0, 20.9 * kDeg)));
  // Across the heading's wrap: -179 deg is 2 deg from 179 deg.
  const Eigen::Isometry3d back = planar(0.0, 0.0, 179 * kDeg);
  EXPECT_TRUE(allowed_by(coarse, fine, back, planar(0.0, 0.0, -179 * kDeg)));
  // Height and tilt by the vertical and tilt bounds (5 cm, 2.5 deg together), not the others.
  Eigen::Isometry3d up = guess;
  up.translation().z() += 0.04;
  EXPECT_TRUE(allowed_by(coarse, fine, guess, up));
  up.translation().z() += 0.02;
  EXPECT_FALSE(allowed_by(coarse, fine, guess, up));
  const auto tilted = [&](double deg) {
    Eigen::Isometry3d t = guess;
    t.linear() = guess.linear() * Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d::UnitX());
    return t;
  };
  EXPECT_TRUE(allowed_by(coarse, fine, guess, tilted(2.4)));
  EXPECT_FALSE(allowed_by(coarse, fine, guess, tilted(2.6)));
  EXPECT_FALSE(allowed_by(coarse, fine, guess, tilted(-2.6)));
}

// A scene's scan from (x, y, yaw) with the scanner 0.8 m above the base, its origin the base's
// pose, range noise `sigma_m`.
Cloud mounted_scan(const test::Scene& scene, double x, double y, double yaw, double sigma_m,
                   std::uint32_t seed) {
  Cloud c =
      test::scan_scene(scene, ScanPattern::kYawing, x, y, yaw, 7, 1'000'000'000, sigma_m, seed);
  c.mount.drive_in_base.translation() = Eigen::Vector3d(0, 0, 0.8);
  c.origin = c.track.front();
  return c;
}

// A room scan from (x, y, yaw) as the loop gets it: in the odometry's frame, `odometry_error`
// (base frame) off the truth.
Cloud odometry_scan(double x, double y, double yaw, const Eigen::Isometry3d& odometry_error,
                    double sigma_m, std::uint32_t seed) {
  const Cloud c = mounted_scan(test::Scene{}, x, y, yaw, sigma_m, seed);
  const Eigen::Isometry3d truth = c.origin.isometry();
  return transformed(c, truth * odometry_error * truth.inverse());
}

TEST(ReconstructionLegs, APathIsCutAtTheLongestLeg) {
  const std::vector<Eigen::Vector2d> path{{0, 0}, {3, 0}, {3, 4}, {6, 4}};  // 10 m
  EXPECT_EQ(truncated(path, 0.0), path);
  EXPECT_EQ(truncated(path, 12.0), path);
  EXPECT_EQ(truncated(path, 10.0), path);
  const std::vector<Eigen::Vector2d> cut{{0, 0}, {3, 0}, {3, 2}};
  EXPECT_EQ(truncated(path, 5.0), cut);
  EXPECT_EQ(truncated(path, 3.0), (std::vector<Eigen::Vector2d>{{0, 0}, {3, 0}}));
  EXPECT_EQ(truncated(path, 1.5), (std::vector<Eigen::Vector2d>{{0, 0}, {1.5, 0}}));
  EXPECT_TRUE(truncated({}, 5.0).empty());
}

TEST(Reconstruction, ARefusedScanIsNoReference) {
  ReconstructionConfig config;
  config.grid_min = {-2, -2};
  config.grid_max = {12, 10};
  Reconstruction loop(config);
  // Scan 0 stands where the odometry says; scan 1's ranges are 12 cm noisy (an RMS above the
  // 2.5 cm the loop accepts), so it is refused and keeps its odometry's pose, 8.5 cm and 1.2 deg
  // off; scan 2, 0.5 m further, has the odometry's motion since scan 1 right, so its guess carries
  // scan 1's error. Fitted to scan 1 as well, it would take some of that error on.
  const Eigen::Isometry3d error1 = planar(0.08, -0.03, 1.2 * kDeg) * planar(0, 0, 0).inverse();
  ASSERT_FALSE(
      loop.add_scan(odometry_scan(3.0, 4.0, 0.2, Eigen::Isometry3d::Identity(), 0.01, 1)).done);
  const ReconstructionStep s1 = loop.add_scan(odometry_scan(4.0, 4.2, 0.3, error1, 0.12, 2));
  EXPECT_FALSE(s1.registered);
  EXPECT_GT(s1.registration.icp.rmse_m, config.max_rmse_m);
  const ReconstructionStep s2 = loop.add_scan(odometry_scan(4.5, 4.2, 0.3, error1, 0.01, 3));
  EXPECT_TRUE(s2.registered);
  EXPECT_EQ(loop.references(), (std::vector<bool>{true, false, true}));
  // A refused scan's drift is its anchor's (scan 0's, none); scan 2's its fit's.
  EXPECT_DOUBLE_EQ(s1.drift.horizontal_m, 0.0);
  EXPECT_DOUBLE_EQ(s2.drift.horizontal_m, config.stop_fit_bounds.horizontal_m);
  EXPECT_DOUBLE_EQ(s2.drift.yaw_rad, config.stop_fit_bounds.yaw_rad);
  // Registered against scan 0 alone, scan 2 lands at its true pose, not at scan 1's error.
  const Eigen::Isometry3d truth2 = planar(4.5, 4.2, 0.3);
  const Eigen::Isometry3d err = truth2.inverse() * s2.pose;
  EXPECT_LT(err.translation().head<2>().norm(), 0.02);
  EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle(), 0.2 * kDeg);
}

// The odometry drifted by `world_error` (its frame off the world's) places a scan of the room
// from (x, y, yaw) at world_error * truth.
Cloud drifted_scan(double x, double y, double yaw, const Eigen::Isometry3d& world_error,
                   std::uint32_t seed) {
  const Eigen::Isometry3d truth = planar(x, y, yaw);
  return odometry_scan(x, y, yaw, truth.inverse() * world_error * truth, 0.01, seed);
}

TEST(Reconstruction, AScanOnTheWayAnchorsTheNextGuess) {
  ReconstructionConfig config;
  config.grid_min = {-2, -2};
  config.grid_max = {12, 10};
  Reconstruction loop(config);
  const Eigen::Isometry3d none = Eigen::Isometry3d::Identity();
  EXPECT_FALSE(loop.localise(drifted_scan(3.0, 4.0, 0.2, none, 1)).tried);  // nothing to fit to
  ASSERT_FALSE(loop.add_scan(drifted_scan(3.0, 4.0, 0.2, none, 2)).done);
  // The odometry's frame drifts 0.1 m and 1.5 deg from the world's on the way (about the world's
  // origin: at the scan on the way 2.5 m on, 0.1 m off; planar() is 0.3 m up: its inverse takes
  // that out again), within what its error model allows over 2.5 m.
  const Eigen::Isometry3d drift = planar(0.1, -0.05, 1.5 * kDeg) * planar(0, 0, 0).inverse();
  // 0.5 m on: below localise_every_m (2 m), only the odometry's path grows.
  const Localisation near = loop.localise(drifted_scan(3.5, 4.0, 0.2, drift, 3));
  EXPECT_FALSE(near.tried);
  EXPECT_FALSE(near.registered);
  // 2.5 m on: registered, at the truth, not where the drifted odometry says.
  const Localisation far = loop.localise(drifted_scan(5.5, 4.2, 0.3, drift, 4));
  ASSERT_TRUE(far.tried);
  EXPECT_TRUE(far.registered);
  const Eigen::Isometry3d err = planar(5.5, 4.2, 0.3).inverse() * far.pose;
  EXPECT_LT(err.translation().head<2>().norm(), 0.02);
  EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle(), 0.2 * kDeg);
  // Not kept: the model holds the stop's scans alone.
  EXPECT_EQ(loop.model().size(), 1u);
  EXPECT_DOUBLE_EQ(far.drift.horizontal_m, config.drive_fit_bounds.horizontal_m);
  // The next is counted from it: 0.3 m on, it is not tried.
  EXPECT_FALSE(loop.localise(drifted_scan(5.8, 4.2, 0.3, drift, 6)).tried);
  // The next stop, the odometry drifted as much: its guess chains from the scan on the way.
  const ReconstructionStep s1 = loop.add_scan(drifted_scan(6.0, 4.2, 0.3, drift, 5));
  const Eigen::Isometry3d guess_err = planar(6.0, 4.2, 0.3).inverse() * s1.guess;
  EXPECT_LT(guess_err.translation().head<2>().norm(), 0.03);
  EXPECT_LT(Eigen::AngleAxisd(guess_err.linear()).angle(), 0.3 * kDeg);
  EXPECT_TRUE(s1.registered);
  // Judged from an anchor as far off as a fit on the way may be: the plausible bounds hold its
  // drift relative to scan 0's.
  EXPECT_GE(s1.plausible.horizontal_m,
            config.drive_fit_bounds.horizontal_m + config.accept_margin.horizontal_m);
  EXPECT_DOUBLE_EQ(s1.drift.horizontal_m, config.stop_fit_bounds.horizontal_m);
}

TEST(ReconstructionBounds, PlausibleOnesHoldTheAnchorsDriftRelativeToTheReferences) {
  const registration::OdometryBounds none{0, 0, 0, 0};
  const registration::OdometryBounds per_m{0.05, 0.0, 1 * kDeg, 0.0};
  const registration::OdometryBounds margin{0.05, 0.02, 0.5 * kDeg, 0.5 * kDeg};
  // From the first scan, nothing but the odometry since and the margin.
  const registration::OdometryBounds first = plausible_bounds(none, {none}, per_m, 2.0, margin);
  EXPECT_DOUBLE_EQ(first.horizontal_m, 0.15);
  EXPECT_DOUBLE_EQ(first.vertical_m, 0.02);
  EXPECT_NEAR(first.yaw_rad, 2.5 * kDeg, 1e-12);
  EXPECT_NEAR(first.tilt_rad, 0.5 * kDeg, 1e-12);
  // An anchor 12 fits down a chain, back among the first scans: the widest difference counts.
  const registration::OdometryBounds chain{0.36, 0.12, 3.6 * kDeg, 2.4 * kDeg};
  const registration::OdometryBounds near{0.33, 0.11, 3.3 * kDeg, 2.2 * kDeg};
  const registration::OdometryBounds back = plausible_bounds(chain, {near, none}, per_m, 0.0, none);
  EXPECT_DOUBLE_EQ(back.horizontal_m, 0.36);
  EXPECT_NEAR(back.yaw_rad, 3.6 * kDeg, 1e-12);
  // Among the chain's own scans, the difference alone.
  const registration::OdometryBounds along = plausible_bounds(chain, {near}, per_m, 0.0, none);
  EXPECT_NEAR(along.horizontal_m, 0.03, 1e-12);
  EXPECT_NEAR(along.tilt_rad, 0.2 * kDeg, 1e-12);
  // The relative drift is that, without growth or margin.
  const registration::OdometryBounds relative = relative_drift(chain, {near, none});
  EXPECT_DOUBLE_EQ(relative.horizontal_m, back.horizontal_m);
  EXPECT_DOUBLE_EQ(relative.vertical_m, back.vertical_m);
  EXPECT_DOUBLE_EQ(relative.yaw_rad, back.yaw_rad);
  EXPECT_DOUBLE_EQ(relative.tilt_rad, back.tilt_rad);
}

// A fit that moved the guess further than the odometry's error model allows for the path since
// the anchor is not taken on a few pairs, however well it fits and although the search reached
// it; on many, when nothing within the model's bounds fits as well, it is (relocalised). The
// same error after a longer path is within them.
TEST(Reconstruction, AFitTheOdometryCannotExplainNeedsManyPairs) {
  ReconstructionConfig config;
  config.grid_min = {-2, -2};
  config.grid_max = {12, 10};
  config.max_leg_m = 1.0;  // the path planned is no longer than the one the scans were taken on
  const Eigen::Isometry3d none = Eigen::Isometry3d::Identity();
  const auto second = [&](const ReconstructionConfig& c, double x, const Eigen::Isometry3d& error) {
    Reconstruction loop(c);
    EXPECT_FALSE(loop.add_scan(odometry_scan(3.0, 4.0, 0.2, none, 0.01, 1)).done);
    return loop.add_scan(odometry_scan(x, 4.0, 0.2, error, 0.01, 2));
  };
  ReconstructionConfig strict = config;
  strict.min_relocalisation_correspondences = 1'000'000'000;
  const Eigen::Isometry3d sideways = planar(0.15, 0.05, 0.0) * planar(0, 0, 0).inverse();
  // 1 m on (1.14 m by the odometry): 15.8 cm off, 10.7 cm plausible (5 cm/m and the 5 cm margin).
  const ReconstructionStep refused = second(strict, 4.0, sideways);
  EXPECT_FALSE(refused.registered);
  EXPECT_FALSE(refused.within_bounds);
  EXPECT_FALSE(refused.relocalised);
  EXPECT_LT(refused.plausible.horizontal_m, 0.12);
  EXPECT_EQ(refused.pose.translation(), refused.guess.translation());
  const ReconstructionStep relocalised = second(config, 4.0, sideways);
  EXPECT_TRUE(relocalised.registered);
  EXPECT_TRUE(relocalised.relocalised);
  EXPECT_FALSE(relocalised.within_bounds);
  EXPECT_GE(relocalised.registration.icp.correspondences,
            config.min_relocalisation_correspondences);
  const Eigen::Isometry3d err = planar(4.0, 4.0, 0.2).inverse() * relocalised.pose;
  EXPECT_LT(err.translation().head<2>().norm(), 0.02);  // at the truth
  // 2.5 m on (2.64 m): 18.2 cm plausible.
  const ReconstructionStep far = second(strict, 5.5, sideways);
  EXPECT_TRUE(far.registered);
  EXPECT_TRUE(far.within_bounds);
  // 1 m on, turned 2.5 deg: 1.5 deg plausible.
  const Eigen::Isometry3d turn = planar(0, 0, 2.5 * kDeg) * planar(0, 0, 0).inverse();
  const ReconstructionStep turned = second(strict, 4.0, turn);
  EXPECT_FALSE(turned.registered);
  EXPECT_FALSE(turned.within_bounds);
}

// One pass (the default) or a coarse pass on 25 cm cubes first: either corrects a stop's guess
// 8.5 cm and 1.2 deg off in the room.
TEST(Reconstruction, OnePassOrCoarseToFineRegistersAStop) {
  for (const double coarse : {0.0, 0.25}) {
    ReconstructionConfig config;
    config.grid_min = {-2, -2};
    config.grid_max = {12, 10};
    config.coarse_voxel_m = coarse;
    Reconstruction loop(config);
    const Eigen::Isometry3d error = planar(0.08, -0.03, 1.2 * kDeg) * planar(0, 0, 0).inverse();
    ASSERT_FALSE(
        loop.add_scan(odometry_scan(3.0, 4.0, 0.2, Eigen::Isometry3d::Identity(), 0.01, 1)).done);
    const ReconstructionStep s1 = loop.add_scan(odometry_scan(4.5, 4.2, 0.3, error, 0.01, 2));
    EXPECT_TRUE(s1.registered) << coarse;
    const Eigen::Isometry3d err = planar(4.5, 4.2, 0.3).inverse() * s1.pose;
    EXPECT_LT(err.translation().head<2>().norm(), 0.02) << coarse;
    EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle(), 0.2 * kDeg) << coarse;
  }
}

// Two rooms, a wall at x = 5 between them with a 1 m door at y = 3.5..4.5, scanned as the loop
// gets it: from (x, y, yaw) in the odometry's frame, drifted by `world_error`.
Cloud two_rooms_scan(double x, double y, double yaw, const Eigen::Isometry3d& world_error,
                     std::uint32_t seed) {
  test::Scene scene;
  scene.boxes = {test::kTable, {{4.9, 0, 0}, {5.1, 3.5, 3}}, {{4.9, 4.5, 0}, {5.1, 8, 3}}};
  return transformed(mounted_scan(scene, x, y, yaw, 0.01, seed), world_error);
}

// Through a door the stops' scans overlap a new room little: against them the stop there is
// refused, and with nothing of that room among the references every later scan in it would be
// too. The scan made in the doorway on the way saw both rooms; registered with it as well, the
// stop lands at its true pose and is a reference.
TEST(Reconstruction, AStopOnNewGroundRegistersWithTheScanOnTheWay) {
  ReconstructionConfig config;
  config.grid_min = {-2, -2};
  config.grid_max = {12, 10};
  const Eigen::Isometry3d none = Eigen::Isometry3d::Identity();
  // The odometry's frame drifts from the world's on the way, a little more by the stop.
  const Eigen::Isometry3d in_door = planar(0.05, -0.03, 0.5 * kDeg) * planar(0, 0, 0).inverse();
  const Eigen::Isometry3d at_stop = planar(0.09, -0.01, 1.0 * kDeg) * planar(0, 0, 0).inverse();
  const auto run = [&](const ReconstructionConfig& c) {
    Reconstruction loop(c);
    EXPECT_FALSE(loop.add_scan(two_rooms_scan(2.0, 4.0, 0.0, none, 1)).done);
    const Localisation door = loop.localise(two_rooms_scan(5.0, 4.0, 0.0, in_door, 2));
    EXPECT_TRUE(door.registered);
    const Eigen::Isometry3d door_err = planar(5.0, 4.0, 0.0).inverse() * door.pose;
    EXPECT_LT(door_err.translation().head<2>().norm(), 0.02);
    return std::pair{loop.add_scan(two_rooms_scan(7.8, 4.0, 0.0, at_stop, 3)), loop.references()};
  };
  ReconstructionConfig without = config;
  without.drive_reference_m = 0.0;
  const auto [refused, refused_references] = run(without);
  EXPECT_FALSE(refused.registered);
  EXPECT_LT(refused.registration.icp.correspondences, config.min_correspondences);
  EXPECT_EQ(refused_references, (std::vector<bool>{true, false}));

  const auto [step, references] = run(config);
  EXPECT_TRUE(step.registered);
  EXPECT_TRUE(step.drive_reference);
  EXPECT_GE(step.registration.icp.correspondences, config.min_correspondences);
  EXPECT_EQ(references, (std::vector<bool>{true, true}));
  const Eigen::Isometry3d truth = planar(7.8, 4.0, 0.0);
  const Eigen::Isometry3d guess_err = truth.inverse() * step.guess;
  EXPECT_GT(guess_err.translation().head<2>().norm(), 0.05);  // the odometry alone is off
  const Eigen::Isometry3d err = truth.inverse() * step.pose;
  EXPECT_LT(err.translation().head<2>().norm(), 0.02);
  EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle(), 0.2 * kDeg);
  // Its drift is the scan on the way's plus its own fit's.
  EXPECT_DOUBLE_EQ(step.drift.horizontal_m,
                   config.drive_fit_bounds.horizontal_m + config.stop_fit_bounds.horizontal_m);

  // Accepted on few pairs (the floor lowered below them), the stop is registered again with the
  // scan on the way too, and the fit on more pairs is kept; unless weak_fit_pairs says none is
  // weak.
  ReconstructionConfig low = config;
  low.min_correspondences = std::max<std::size_t>(1, refused.registration.icp.correspondences / 2);
  ReconstructionConfig never = low;
  never.weak_fit_pairs = 0;
  const auto [weak, weak_references] = run(never);
  ASSERT_TRUE(weak.registered);
  EXPECT_FALSE(weak.drive_reference);
  EXPECT_LT(weak.registration.icp.correspondences, low.weak_fit_pairs);
  const auto [retried, retried_references] = run(low);
  EXPECT_TRUE(retried.registered);
  EXPECT_TRUE(retried.drive_reference);
  EXPECT_GT(retried.registration.icp.correspondences, weak.registration.icp.correspondences);
  const Eigen::Isometry3d retried_err = truth.inverse() * retried.pose;
  EXPECT_LT(retried_err.translation().head<2>().norm(), 0.02);
}

// The sonar stopped the robot on its way: replan() goes round what it saw to the same end, and the
// track the next scan marks free is what was driven; abandon_leg() drops the target for good.
TEST(Reconstruction, TheRobotPlansRoundWhatTheSonarSawOrGivesTheTargetUp) {
  ReconstructionConfig config;
  config.grid_min = {-2, -2};
  config.grid_max = {12, 10};
  const Eigen::Isometry3d none = Eigen::Isometry3d::Identity();
  Reconstruction loop(config);
  const ReconstructionStep s0 = loop.add_scan(odometry_scan(3.0, 4.0, 0.2, none, 0.01, 1));
  ASSERT_FALSE(s0.done);
  ASSERT_GE(s0.path.size(), 2u);
  const Eigen::Vector2d a = s0.path[0], b = s0.path[1], end = s0.path.back();
  ASSERT_GT((b - a).norm(), 1.5);
  // Stopped 0.5 m along the first leg, a person 0.6 m ahead on it.
  const Eigen::Vector2d u = (b - a).normalized();
  const Eigen::Vector2d from = a + 0.5 * u, person = from + 0.6 * u;
  const auto round = loop.replan(from, 1, {person});
  ASSERT_TRUE(round);
  EXPECT_EQ(round->front(), from);
  EXPECT_LE((round->back() - s0.plan.target).norm(), config.path.goal_tolerance_m + 1e-9);
  EXPECT_GT(round->size(), 2u);
  for (std::size_t i = 0; i + 1 < round->size(); ++i) {
    const Eigen::Vector2d p = (*round)[i], q = (*round)[i + 1];
    const double t = std::clamp((person - p).dot(q - p) / (q - p).squaredNorm(), 0.0, 1.0);
    EXPECT_GT((p + t * (q - p) - person).norm(), config.obstacle_radius_m - 0.1) << i;
  }
  // An echo the robot stands closer to than obstacle_radius_m does not wall it in.
  EXPECT_TRUE(loop.replan(from, 1, {from + 0.25 * u}));
  // Someone beside the goal: the way round still ends within the path's tolerance of the step's
  // target; so does the next way, once they are gone (aimed at the last way's end instead, each
  // replan could creep a tolerance further from it).
  const double tolerance = config.path.goal_tolerance_m + 1e-9;
  EXPECT_LE((end - s0.plan.target).norm(), tolerance);
  const auto beside = loop.replan(from, 1, {s0.plan.target + 0.3 * u});
  ASSERT_TRUE(beside);
  EXPECT_LE((beside->back() - s0.plan.target).norm(), tolerance);
  const auto gone = loop.replan(from, 1, {});
  ASSERT_TRUE(gone);
  EXPECT_LE((gone->back() - s0.plan.target).norm(), tolerance);
  // Given up: the next scan, from where the robot stands, plans elsewhere.
  loop.abandon_leg(from, 1);
  const ReconstructionStep s1 =
      loop.add_scan(odometry_scan(from.x(), from.y(), std::atan2(u.y(), u.x()), none, 0.01, 2));
  ASSERT_FALSE(s1.done);
  EXPECT_GT((s1.plan.target - s0.plan.target).norm(), config.planner.repeat_radius_m);
}

// Wedged where the sonar blocks every way out, the robot backs out along the path it came by.
TEST(Reconstruction, TheRobotRetreatsTheWayItCame) {
  ReconstructionConfig config;
  config.grid_min = {-2, -2};
  config.grid_max = {12, 10};
  const Eigen::Isometry3d none = Eigen::Isometry3d::Identity();
  Reconstruction loop(config);
  const ReconstructionStep s0 = loop.add_scan(odometry_scan(3.0, 4.0, 0.2, none, 0.01, 1));
  ASSERT_FALSE(s0.done);
  EXPECT_TRUE(loop.retreat({3.0, 4.0}, 1.0).empty());  // it came by no path
  const std::vector<Eigen::Vector2d> way = s0.path;
  double length = 0.0;
  for (std::size_t i = 1; i < way.size(); ++i) length += (way[i] - way[i - 1]).norm();
  ASSERT_GT(length, 1.5);
  const Eigen::Vector2d end = way.back(), d = way[way.size() - 2] - end;
  ASSERT_FALSE(
      loop.add_scan(odometry_scan(end.x(), end.y(), std::atan2(-d.y(), -d.x()), none, 0.01, 2))
          .done);
  const std::vector<Eigen::Vector2d> back = loop.retreat(end, 1.0);
  ASSERT_GE(back.size(), 2u);
  EXPECT_EQ(back.front(), end);
  double driven = 0.0;
  for (std::size_t i = 1; i < back.size(); ++i) driven += (back[i] - back[i - 1]).norm();
  EXPECT_NEAR(driven, 1.0, 1e-6);
  // Every point of it on the way in (to the registered pose's millimetres).
  for (const Eigen::Vector2d& p : back) {
    double nearest = 1e9;
    for (std::size_t i = 1; i < way.size(); ++i) {
      const Eigen::Vector2d a = way[i - 1], b = way[i];
      const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      nearest = std::min(nearest, (a + t * (b - a) - p).norm());
    }
    EXPECT_LT(nearest, 0.01);
  }
}

}  // namespace
}  // namespace yawscan::core::reconstruct
