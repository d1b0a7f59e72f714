// Scoring a reconstruction (eval/reconstruct_eval.hpp) on a hand-made room — a 4 x 3 x 2.5 m box
// of triangles: lines of sight blocked by a triangle and not by one beside them; a model that
// samples every surface densely covers the visible area (the outside faces of the room are not
// visible), half of it half; two scans from places far apart cover it from two directions, one
// scan from one; a surface seen only edge-on is not visible; the area splits by kind of surface;
// the pose errors are the registered poses' distances from the true ones.
#include "yawscan/eval/reconstruct_eval.hpp"

#include <gtest/gtest.h>

#include "yawscan/eval/surface_distance.hpp"

namespace yawscan::eval {
namespace {

using Eigen::Vector3d;

void quad(std::vector<Triangle>& t, Vector3d a, Vector3d b, Vector3d c, Vector3d d) {
  t.push_back({a, b, c});
  t.push_back({a, c, d});
}

// The room's six faces, each once (two-sided surfaces, like the world mesh).
TruthMesh room() {
  TruthMesh m;
  auto& t = m.triangles;
  const double X = 4, Y = 3, Z = 2.5;
  quad(t, {0, 0, 0}, {X, 0, 0}, {X, Y, 0}, {0, Y, 0});
  quad(t, {0, 0, Z}, {X, 0, Z}, {X, Y, Z}, {0, Y, Z});
  quad(t, {0, 0, 0}, {X, 0, 0}, {X, 0, Z}, {0, 0, Z});
  quad(t, {0, Y, 0}, {X, Y, 0}, {X, Y, Z}, {0, Y, Z});
  quad(t, {0, 0, 0}, {0, Y, 0}, {0, Y, Z}, {0, 0, Z});
  quad(t, {X, 0, 0}, {X, Y, 0}, {X, Y, Z}, {X, 0, Z});
  return m;
}

// Points every 1 cm on the room's faces, those with x < `x_max` only.
core::Cloud dense_model(double x_max) {
  core::Cloud c;
  auto add = [&](const Vector3d& p) {
    if (p.x() >= x_max) return;
    core::CloudPoint q;
    q.world = p.cast<float>();
    c.push(q);
  };
  for (double u = 0.005; u < 4.0; u += 0.01)
    for (double v = 0.005; v < 3.0; v += 0.01) {
      add({u, v, 0.0});
      add({u, v, 2.5});
    }
  for (double u = 0.005; u < 4.0; u += 0.01)
    for (double w = 0.005; w < 2.5; w += 0.01) {
      add({u, 0.0, w});
      add({u, 3.0, w});
    }
  for (double v = 0.005; v < 3.0; v += 0.01)
    for (double w = 0.005; w < 2.5; w += 0.01) {
      add({0.0, v, w});
      add({4.0, v, w});
    }
  return c;
}

Eigen::Isometry3d at(double x, double y) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Vector3d(x, y, 0);
  return t;
}

ReconstructEvalConfig coarse() {
  ReconstructEvalConfig c;
  c.sample_spacing_m = 0.25;
  return c;
}

TEST(SegmentHits, BlockedByATriangleNotBesideIt) {
  const SurfaceDistance s({Triangle{{1, -1, -1}, {1, 1, -1}, {1, 0, 1}}});
  EXPECT_TRUE(s.segment_hits({0, 0, 0}, {2, 0, 0}, 0.0));
  EXPECT_FALSE(s.segment_hits({0, 0, 0}, {0.9, 0, 0}, 0.0));   // stops short
  EXPECT_FALSE(s.segment_hits({0, 3, 0}, {2, 3, 0}, 0.0));     // passes beside
  EXPECT_FALSE(s.segment_hits({0, 0, 0}, {1.0, 0, 0}, 0.02));  // ends on it: the margin
}

TEST(ReconstructEval, ADenseModelCoversTheVisibleSurface) {
  const TruthMesh m = room();
  const std::vector<core::Cloud> model{dense_model(10.0)};
  const ReconstructEval e = evaluate_reconstruction(m, {at(2, 1.5)}, {at(2, 1.5)}, model, coarse());
  EXPECT_NEAR(e.surface_area_m2, 2 * (12 + 10 + 7.5), 0.05);
  EXPECT_NEAR(e.visible_area_m2, e.surface_area_m2, 0.05 * e.surface_area_m2);
  EXPECT_GT(e.covered, 0.99);
  EXPECT_DOUBLE_EQ(e.two_directions, 0.0);  // one scan
  ASSERT_EQ(e.covered_after.size(), 1u);
  EXPECT_DOUBLE_EQ(e.covered_after[0], e.covered);
  EXPECT_GT(e.viewpoints, 10u);
}

TEST(ReconstructEval, HalfAModelHalfCoversAndTwoPlacesGiveTwoDirections) {
  const TruthMesh m = room();
  const ReconstructEval half =
      evaluate_reconstruction(m, {at(2, 1.5)}, {at(2, 1.5)}, {dense_model(2.0)}, coarse());
  EXPECT_NEAR(half.covered, 0.5, 0.05);
  const std::vector<core::Cloud> two{dense_model(10.0), dense_model(10.0)};
  const ReconstructEval e = evaluate_reconstruction(m, {at(0.8, 0.8), at(3.2, 2.2)},
                                                    {at(0.8, 0.8), at(3.2, 2.2)}, two, coarse());
  EXPECT_GT(e.two_directions, 0.8);
  ASSERT_EQ(e.covered_after.size(), 2u);
  EXPECT_GT(e.covered_after[0], 0.99);  // the first scan's points already cover it all
}

// A table's top at the scanner's height is seen edge-on from every viewpoint: not visible (it
// was, with the line of sight alone); the room's area splits into floor, ceiling and the rest.
TEST(ReconstructEval, ASurfaceSeenOnlyEdgeOnIsNotVisibleAndKindsSplitTheArea) {
  TruthMesh m = room();
  const double top = 0.75;  // ReconstructEvalConfig::scanner_height_m above the floor
  quad(m.triangles, {1.0, 2.0, top}, {2.0, 2.0, top}, {2.0, 2.5, top}, {1.0, 2.5, top});
  const std::vector<core::Cloud> model{dense_model(10.0)};
  ReconstructEvalConfig c = coarse();
  const ReconstructEval e = evaluate_reconstruction(m, {at(3, 1)}, {at(3, 1)}, model, c);
  c.min_incidence_deg = 0.0;
  const ReconstructEval edge_on = evaluate_reconstruction(m, {at(3, 1)}, {at(3, 1)}, model, c);
  EXPECT_NEAR(edge_on.visible_area_m2 - e.visible_area_m2, 0.5, 0.01);
  EXPECT_GT(e.covered, 0.99);
  EXPECT_LT(edge_on.covered, e.covered);
  const auto& floor = e.by_kind[std::size_t(SurfaceKind::kFloor)];
  const auto& ceiling = e.by_kind[std::size_t(SurfaceKind::kCeiling)];
  const auto& rest = e.by_kind[std::size_t(SurfaceKind::kWallsAndObjects)];
  EXPECT_NEAR(floor.visible_m2, 12.0, 0.3);
  EXPECT_NEAR(ceiling.visible_m2, 12.0, 0.3);
  EXPECT_NEAR(rest.visible_m2, 2 * (10.0 + 7.5), 0.5);
  EXPECT_NEAR(floor.visible_m2 + ceiling.visible_m2 + rest.visible_m2, e.visible_area_m2, 1e-9);
  EXPECT_NEAR(
      edge_on.by_kind[std::size_t(SurfaceKind::kWallsAndObjects)].visible_m2 - rest.visible_m2, 0.5,
      0.01);  // the table's top is an object
  EXPECT_NEAR(floor.covered_m2 + ceiling.covered_m2 + rest.covered_m2,
              e.covered * e.visible_area_m2, 1e-9);
  // With object ids the mesh says what is what: the ceiling's two triangles labelled a box (kind
  // 2), the rest walls (kind 1), the floor's a floor (kind 4).
  TruthMesh labelled = m;
  labelled.object.assign(labelled.triangles.size(), 1u << 24);
  labelled.object[0] = labelled.object[1] = 4u << 24;
  labelled.object[2] = labelled.object[3] = 2u << 24;
  const ReconstructEval by_id =
      evaluate_reconstruction(labelled, {at(3, 1)}, {at(3, 1)}, model, coarse());
  EXPECT_NEAR(by_id.by_kind[std::size_t(SurfaceKind::kFloor)].visible_m2, floor.visible_m2, 1e-9);
  EXPECT_DOUBLE_EQ(by_id.by_kind[std::size_t(SurfaceKind::kCeiling)].visible_m2, 0.0);
  EXPECT_NEAR(by_id.by_kind[std::size_t(SurfaceKind::kWallsAndObjects)].visible_m2,
              rest.visible_m2 + ceiling.visible_m2, 1e-9);
}

TEST(ReconstructEval, PoseErrorsAreTheRegisteredPosesDistances) {
  const TruthMesh m = room();
  Eigen::Isometry3d turned = at(2.03, 1.5);
  turned.linear() = Eigen::AngleAxisd(0.01, Vector3d::UnitZ()).toRotationMatrix();
  const ReconstructEval e = evaluate_reconstruction(m, {at(1, 1), at(2, 1.5)}, {at(1, 1), turned},
                                                    {core::Cloud{}, core::Cloud{}}, coarse());
  ASSERT_EQ(e.poses.size(), 2u);
  EXPECT_DOUBLE_EQ(e.poses[0].translation_m, 0.0);
  EXPECT_NEAR(e.poses[1].translation_m, 0.03, 1e-9);
  EXPECT_NEAR(e.poses[1].yaw_deg, 0.5729578, 1e-6);
  EXPECT_NEAR(e.max_translation_m, 0.03, 1e-9);
  EXPECT_NEAR(e.mean_translation_m, 0.015, 1e-9);
  EXPECT_DOUBLE_EQ(e.covered, 0.0);
}

TEST(ScanPosesCsv, ParsesAndRefusesWithTheLine) {
  auto p = parse_scan_poses_csv(
      "scan,t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad\n0,0,1,2,0,0,0,0.5\n1,4.8,3,2,0,0,0,-1\n",
      "scan_poses.csv");
  ASSERT_TRUE(p) << p.error().message;
  ASSERT_EQ(p->size(), 2u);
  EXPECT_NEAR((*p)[1].translation().x(), 3.0, 1e-12);
  EXPECT_NEAR(std::atan2((*p)[0].linear()(1, 0), (*p)[0].linear()(0, 0)), 0.5, 1e-12);
  auto bad = parse_scan_poses_csv("h\n0,0,1,2,0,0,0,0\n2,0,1,2,0,0,0,0\n", "s.csv");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("s.csv:3"), std::string::npos) << bad.error().message;
}

}  // namespace
}  // namespace yawscan::eval
