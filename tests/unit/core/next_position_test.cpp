// The next scanning position (paper 000 §4.2, §6.2) on hand-made hexahedral maps: R(r) and its
// two factors, the 8 direction trees, equation 4's weighting of open directions, and the rules —
// the best position, the second best when the best repeats a node, going back to the nearest open
// tree from a dead end, erasing trees by later scans, never proposing a rejected target, stopping
// when no tree is left.
#include "yawscan/core/reconstruct/next_position.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace yawscan::core::reconstruct {
namespace {

// A 20 x 20 m map at 0.1 m, every cell movable and scored 0, the scanner at `at`.
HexMap flat_map(const Eigen::Vector2d& at) {
  HexMap m;
  m.size = 201;
  m.layers = 1;
  m.cell_m = 0.1;
  m.origin = at - Eigen::Vector2d::Constant(100.5 * 0.1);
  m.scanner_cell = 100 * m.size + 100;
  const std::size_t cells = std::size_t(m.size) * std::size_t(m.size);
  m.motion.assign(cells, Motion::kMovable);
  m.coverage.assign(cells, 0.0f);
  m.hac.assign(cells, 0.0f);
  m.cac.assign(cells, 0.0f);
  m.conflicted.assign(cells, 0);
  m.blocked.assign(cells, 0);
  return m;
}

void put(HexMap& m, double x, double y, float s) {
  const int c = m.cell_of(x, y);
  ASSERT_GE(c, 0);
  m.coverage[std::size_t(c)] = s;
}

TEST(ReliableRange, RisesWithOverlapAndFallsWithRange) {
  PlannerConfig c;
  EXPECT_DOUBLE_EQ(reliable_range_weight(0.0, c), 0.0);  // the same place: nothing new
  EXPECT_NEAR(overlap_reliability(1.0, c), 0.5, 1e-12);  // half way to overlap_full_m
  EXPECT_DOUBLE_EQ(reliable_range_weight(c.overlap_full_m, c), 1.0);
  EXPECT_DOUBLE_EQ(reliable_range_weight(c.reliable_range_m, c), 1.0);
  EXPECT_NEAR(range_reliability(0.5 * (c.reliable_range_m + c.max_range_m), c), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(reliable_range_weight(c.max_range_m, c), 0.0);
  double last = 1.0;
  for (double r = c.reliable_range_m; r <= c.max_range_m; r += 0.1) {
    EXPECT_LE(range_reliability(r, c), last + 1e-12) << r;
    last = range_reliability(r, c);
  }
}

TEST(DirectionTrees, EightSectorsOf45Degrees) {
  EXPECT_EQ(tree_of({1, 0}), 0);
  EXPECT_EQ(tree_of({1, 1}), 1);
  EXPECT_EQ(tree_of({0, 1}), 2);
  EXPECT_EQ(tree_of({-1, 0}), 4);
  EXPECT_EQ(tree_of({0, -1}), 6);
  EXPECT_EQ(tree_of({1, -0.3}), 0);  // -17 deg: still east
  EXPECT_EQ(tree_of({1, -0.5}), 7);  // -27 deg: south-east
}

TEST(NextPosition, TakesTheBestPositionInAnOpenTree) {
  HexMap m = flat_map({0, 0});
  put(m, 4.0, 0.0, 1000.0f);  // east, 4 m
  put(m, 0.0, 3.0, 600.0f);   // north, 3 m
  TopologicalMap topo;
  topo.add_scan(m);
  ASSERT_EQ(topo.nodes().size(), 1u);
  const ScanNode& n = topo.nodes()[0];
  EXPECT_TRUE(n.open[0]);
  EXPECT_TRUE(n.open[2]);
  EXPECT_FALSE(n.open[4]);  // nothing to gain west
  EXPECT_EQ(topo.open_trees(), 2);
  const Plan p = topo.next(m);
  EXPECT_EQ(p.decision, Decision::kBest);
  EXPECT_NEAR((p.target - Eigen::Vector2d(4.0, 0.0)).norm(), 0.0, 0.1);
  EXPECT_EQ(p.tree, 0);
  EXPECT_NEAR(p.gain, 1000.0, 1.0);
  // Eq. 3 scores it 1 (k = 1 / max S), eq. 4 as well: its tree is open.
  const auto e3 = position_scores(m, topo.config(), nullptr);
  EXPECT_NEAR(e3[std::size_t(m.cell_of(4.0, 0.0))], 1.0, 1e-6);
}

TEST(NextPosition, EquationFourWeighsErasedDirectionsDown) {
  HexMap m = flat_map({0, 0});
  put(m, 4.0, 0.0, 1000.0f);
  ScanNode node;
  node.open.fill(true);
  node.open[0] = false;  // east erased
  const PlannerConfig c;
  const auto e4 = position_scores(m, c, &node);
  EXPECT_NEAR(e4[std::size_t(m.cell_of(4.0, 0.0))], c.closed_weight, 1e-6);
  node.open[0] = true;
  const auto open = position_scores(m, c, &node);
  EXPECT_NEAR(open[std::size_t(m.cell_of(4.0, 0.0))], 1.0, 1e-6);
}

TEST(NextPosition, TakesTheSecondBestWhenTheBestRepeatsANode) {
  // The first scan at the origin; the second at (5, 0), beyond the reach that would erase the
  // trees between them. From there the best cell is back near the origin (it repeats node 0), so
  // the second best (north of the second node) is taken.
  TopologicalMap topo;
  HexMap first = flat_map({0, 0});
  put(first, 5.0, 0.0, 1000.0f);
  topo.add_scan(first);
  HexMap second = flat_map({5.0, 0.0});
  put(second, 0.3, 0.0, 50000.0f);  // 0.3 m from node 0: the best by eq. 4 even weighed down
  put(second, 5.0, 3.0, 800.0f);
  topo.add_scan(second);
  EXPECT_FALSE(topo.nodes()[1].open[4]);  // its only candidate repeats a node
  const Plan p = topo.next(second);
  EXPECT_EQ(p.decision, Decision::kSecondBest);
  EXPECT_NEAR((p.target - Eigen::Vector2d(5.0, 3.0)).norm(), 0.0, 0.1);
  EXPECT_EQ(p.node, 1);
  EXPECT_EQ(p.tree, 2);
}

TEST(NextPosition, ANodeCloseByErasesTheTreesBetweenThem) {
  TopologicalMap topo;
  HexMap first = flat_map({0, 0});
  put(first, 3.0, 0.0, 1000.0f);
  put(first, 6.0, 0.3, 1000.0f);
  topo.add_scan(first);
  HexMap second = flat_map({3.0, 0.0});
  put(second, -1.5, 0.0, 1000.0f);  // west of node 1, past node 0: its west tree would open
  put(second, 6.0, 0.0, 1000.0f);
  topo.add_scan(second);
  // The connection: node 0's east tree (towards node 1) and node 1's west tree are erased.
  EXPECT_FALSE(topo.nodes()[0].open[0]);
  EXPECT_FALSE(topo.nodes()[1].open[4]);
  EXPECT_TRUE(topo.nodes()[1].open[0]);
}

TEST(NextPosition, GoesBackToTheNearestOpenTreeFromADeadEnd) {
  TopologicalMap topo;
  HexMap first = flat_map({0, 0});
  put(first, 0.0, 4.0, 400.0f);   // north of node 0, kept in its tree 2
  put(first, 4.0, 0.0, 1000.0f);  // east: where the robot goes (and ends up farther)
  topo.add_scan(first);
  // From (9, 0) the north spot still holds S = 400 but lies 9.8 m away, where R(r) leaves less
  // than min_gain of it: nothing to gain from here, a dead end.
  HexMap second = flat_map({9.0, 0.0});
  put(second, 0.0, 4.0, 400.0f);
  topo.add_scan(second);
  EXPECT_EQ(topo.nodes()[1].open, (std::array<bool, 8>{}));
  EXPECT_TRUE(topo.nodes()[0].open[2]);
  const Plan p = topo.next(second);
  EXPECT_EQ(p.decision, Decision::kGoBack);
  EXPECT_EQ(p.node, 0);
  EXPECT_EQ(p.tree, 2);
  EXPECT_NEAR((p.target - Eigen::Vector2d(0.0, 4.0)).norm(), 0.0, 0.1);
}

TEST(NextPosition, LaterScansEraseKeptCandidatesAndTheLoopStops) {
  TopologicalMap topo;
  HexMap first = flat_map({0, 0});
  put(first, 0.0, 4.0, 900.0f);
  put(first, 4.0, 0.0, 1000.0f);
  topo.add_scan(first);
  // A scan at (4, 0) whose map shows nothing left at (0, 4) (its S there is 0): erased.
  topo.add_scan(flat_map({4.0, 0.0}));
  EXPECT_EQ(topo.open_trees(), 0);
  EXPECT_EQ(topo.next(flat_map({4.0, 0.0})).decision, Decision::kStop);
}

TEST(NextPosition, NeverProposesARejectedTargetAgain) {
  TopologicalMap topo;
  HexMap m = flat_map({0, 0});
  put(m, 4.0, 0.0, 1000.0f);
  put(m, 0.0, 3.0, 600.0f);
  topo.add_scan(m);
  const Plan p = topo.next(m);
  topo.reject(p.target);
  const Plan q = topo.next(m);
  EXPECT_GT((q.target - p.target).norm(), topo.config().repeat_radius_m);
  EXPECT_NEAR((q.target - Eigen::Vector2d(0.0, 3.0)).norm(), 0.0, 0.1);
  topo.reject(q.target);
  EXPECT_EQ(topo.next(m).decision, Decision::kStop);
  EXPECT_STREQ(to_string(Decision::kGoBack), "go_back");
}

}  // namespace
}  // namespace yawscan::core::reconstruct
