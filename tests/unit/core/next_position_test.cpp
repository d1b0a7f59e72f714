// The next scanning position (paper 000 §4.2, §6.2) on hand-made hexahedral maps: R(r) and its
// two factors, equation 3's range cost (by the straight line or the path the robot would drive),
// the 8 direction trees, equation 4's weighting of open directions, and the rules —
// the best position, the second best when the best repeats a node, going back to the nearest open
// tree (by the path) from a dead end, or to the one worth most per way, a saturated gain,
// exploration before detail, erasing
// trees by later scans, never proposing a rejected
// target, stopping when no tree is left.
#include "yawscan/core/reconstruct/next_position.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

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

// The plan from `second` after the scans `first` and `second`.
Plan plan_after(const PlannerConfig& c, const HexMap& first, const HexMap& second) {
  TopologicalMap topo(c);
  topo.add_scan(first);
  topo.add_scan(second);
  return topo.next(second);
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

// Equation 3's r: a position's gain per time, the drive there plus a scan (scan_cost_m).
TEST(NextPosition, ANearPositionBeatsAFarOneWithALittleMoreToSee) {
  HexMap m = flat_map({0, 0});
  put(m, 3.0, 0.0, 1000.0f);  // east, 3 m
  put(m, 0.0, 6.0, 1400.0f);  // north, 6 m: 40 % more, twice as far
  PlannerConfig by_gain;
  by_gain.scan_cost_m = 0.0;
  TopologicalMap plain(by_gain);
  plain.add_scan(m);
  EXPECT_NEAR((plain.next(m).target - Eigen::Vector2d(0.0, 6.0)).norm(), 0.0, 0.1);
  TopologicalMap timed;  // scan_cost_m 6: 1000 * 6 / 9 = 667 against 1400 * 6 / 12 = 700
  timed.add_scan(m);
  EXPECT_NEAR((timed.next(m).target - Eigen::Vector2d(0.0, 6.0)).norm(), 0.0, 0.1);
  put(m, 0.0, 6.0, 1200.0f);  // 600 now: the near one wins
  TopologicalMap again;
  again.add_scan(m);
  EXPECT_NEAR((again.next(m).target - Eigen::Vector2d(3.0, 0.0)).norm(), 0.0, 0.1);
  EXPECT_NEAR(range_cost_weight(3.0, again.config()), 6.0 / 9.0, 1e-12);
  EXPECT_DOUBLE_EQ(range_cost_weight(3.0, by_gain), 1.0);
  // E stays in [0, 1]: k normalises the best cell to 1.
  const auto e3 = position_scores(m, again.config(), nullptr);
  EXPECT_NEAR(e3[std::size_t(m.cell_of(3.0, 0.0))], 1.0, 1e-6);
  EXPECT_NEAR(e3[std::size_t(m.cell_of(0.0, 6.0))], 600.0 / 666.67, 1e-3);
}

// NBVP's weight instead, exp(-λ·d): far positions fall off much faster than by the gain per time.
TEST(NextPosition, AnExponentialWayWeightKeepsTheRobotNear) {
  HexMap m = flat_map({0, 0});
  put(m, 3.0, 0.0, 1000.0f);
  put(m, 0.0, 6.0, 1400.0f);  // by the gain per time the far one wins (700 against 667)
  PlannerConfig c;
  c.way_decay_per_m = 0.25;  // 1000 * e^-0.75 = 472 against 1400 * e^-1.5 = 312
  TopologicalMap decayed(c);
  decayed.add_scan(m);
  EXPECT_NEAR((decayed.next(m).target - Eigen::Vector2d(3.0, 0.0)).norm(), 0.0, 0.1);
  EXPECT_NEAR(range_cost_weight(3.0, c), std::exp(-0.75), 1e-12);
  EXPECT_NEAR(range_cost_weight(-1.0, c), 1.0, 1e-12);
  put(m, 0.0, 6.0, 3200.0f);  // 714: worth the way again
  TopologicalMap again(c);
  again.add_scan(m);
  EXPECT_NEAR((again.next(m).target - Eigen::Vector2d(0.0, 6.0)).norm(), 0.0, 0.1);
}

// With the path the robot would drive: a room behind a wall is as far as the way round, and a
// position no path reaches is never proposed.
TEST(NextPosition, ThePathsLengthIsTheRangesCost) {
  HexMap m = flat_map({0, 0});
  put(m, 3.0, 0.0, 1000.0f);
  put(m, 0.0, 3.0, 900.0f);
  TopologicalMap topo;
  topo.add_scan(m);
  EXPECT_NEAR((topo.next(m).target - Eigen::Vector2d(3.0, 0.0)).norm(), 0.0, 0.1);
  // East lies behind a wall, 12 m round it: north wins.
  const Travel round = [](const Eigen::Vector2d& p) { return p.x() > 1.0 ? 12.0 : p.norm(); };
  const Plan p = topo.next(m, round);
  EXPECT_EQ(p.decision, Decision::kBest);
  EXPECT_NEAR((p.target - Eigen::Vector2d(0.0, 3.0)).norm(), 0.0, 0.1);
  // North unreachable as well: only east is left.
  const Travel walled = [](const Eigen::Vector2d& q) {
    return q.x() > 1.0 ? 12.0 : std::numeric_limits<double>::infinity();
  };
  EXPECT_NEAR((topo.next(m, walled).target - Eigen::Vector2d(3.0, 0.0)).norm(), 0.0, 0.1);
  const auto e = position_scores(m, topo.config(), nullptr, walled);
  EXPECT_EQ(e[std::size_t(m.cell_of(0.0, 3.0))], 0.0f);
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

// Going back by the path: the kept candidate nearest by the way there, one no path reaches last.
TEST(NextPosition, GoesBackToTheOpenTreeNearestByThePath) {
  TopologicalMap topo;
  HexMap first = flat_map({0, 0});
  put(first, 0.0, 4.0, 400.0f);   // north of node 0
  put(first, 0.0, -3.0, 400.0f);  // south of node 0
  put(first, 4.0, 0.0, 1000.0f);
  topo.add_scan(first);
  HexMap second = flat_map({9.0, 0.0});  // both still to be seen, too far to gain from here
  put(second, 0.0, 4.0, 400.0f);
  put(second, 0.0, -3.0, 400.0f);
  topo.add_scan(second);
  // By the straight line south (9.5 m) is nearer than north (9.8 m) ...
  EXPECT_NEAR((topo.next(second).target - Eigen::Vector2d(0.0, -3.0)).norm(), 0.0, 0.1);
  // ... but the way south is 20 m long: north.
  const Travel long_south = [](const Eigen::Vector2d& p) {
    return p.y() < 0.0 ? 20.0 : (p - Eigen::Vector2d(9.0, 0.0)).norm();
  };
  const Plan p = topo.next(second, long_south);
  EXPECT_EQ(p.decision, Decision::kGoBack);
  EXPECT_NEAR((p.target - Eigen::Vector2d(0.0, 4.0)).norm(), 0.0, 0.1);
  // No path north: south, however long; no path anywhere: the nearest by the line, to reject.
  const Travel no_north = [](const Eigen::Vector2d& q) {
    return q.y() > 0.0 ? std::numeric_limits<double>::infinity() : 20.0;
  };
  EXPECT_NEAR((topo.next(second, no_north).target - Eigen::Vector2d(0.0, -3.0)).norm(), 0.0, 0.1);
  const Travel none = [](const Eigen::Vector2d&) {
    return std::numeric_limits<double>::infinity();
  };
  const Plan blind = topo.next(second, none);
  EXPECT_EQ(blind.decision, Decision::kGoBack);
  EXPECT_NEAR((blind.target - Eigen::Vector2d(0.0, -3.0)).norm(), 0.0, 0.1);
}

// Going back by worth: the kept candidate with the most to see now per way there (equation 3's
// weight), not the nearest; with a saturated gain, near again; kWhenWorthMore before the current
// node's own best too.
TEST(NextPosition, GoesBackToTheOpenTreeWorthMostPerWay) {
  HexMap first = flat_map({0, 0});
  put(first, 0.0, 4.0, 2000.0f);  // north of node 0: much to see
  put(first, 0.0, -3.0, 400.0f);  // south: little
  put(first, 4.0, 0.0, 1000.0f);
  // From (9, 0) both lie beyond a max_range_m of 9 m: a dead end. South is the nearer (9.5 m,
  // 9.8 m).
  HexMap second = flat_map({9.0, 0.0});
  put(second, 0.0, 4.0, 1000.0f);  // half seen since: 1000 * 6 / 15.8 = 378 per way, south 155
  put(second, 0.0, -3.0, 400.0f);
  const auto plan_with = [&](const PlannerConfig& c, const HexMap& at) {
    return plan_after(c, first, at);
  };
  PlannerConfig nearest;
  nearest.max_range_m = 9.0;
  PlannerConfig worth = nearest, saturated = nearest, before_best = nearest;
  worth.go_back = GoBack::kGainPerWay;
  saturated.go_back = GoBack::kGainPerWay;
  saturated.gain_saturation = 300.0;  // both count 300: the nearer wins
  before_best.go_back = GoBack::kWhenWorthMore;
  const Plan n = plan_with(nearest, second);
  EXPECT_EQ(n.decision, Decision::kGoBack);
  EXPECT_NEAR((n.target - Eigen::Vector2d(0.0, -3.0)).norm(), 0.0, 0.1);
  const Plan w = plan_with(worth, second);
  EXPECT_EQ(w.decision, Decision::kGoBack);
  EXPECT_NEAR((w.target - Eigen::Vector2d(0.0, 4.0)).norm(), 0.0, 0.1);
  EXPECT_NEAR(w.gain, 1000.0, 1e-3);  // the latest map's S near it, R(4 m) = 1 from node 0
  EXPECT_NEAR(w.score, 1000.0 * range_cost_weight(std::hypot(9.0, 4.0), worth), 1.0);
  EXPECT_NEAR((plan_with(saturated, second).target - Eigen::Vector2d(0.0, -3.0)).norm(), 0.0, 0.1);
  // A little to see 3 m north of the robot: 200 * 6 / 9 = 133 per way against north's 378.
  HexMap little = second;
  put(little, 9.0, 3.0, 200.0f);
  const Plan own = plan_with(worth, little);
  EXPECT_EQ(own.decision, Decision::kBest);
  EXPECT_NEAR((own.target - Eigen::Vector2d(9.0, 3.0)).norm(), 0.0, 0.1);
  const Plan back = plan_with(before_best, little);
  EXPECT_EQ(back.decision, Decision::kGoBack);
  EXPECT_NEAR((back.target - Eigen::Vector2d(0.0, 4.0)).norm(), 0.0, 0.1);
  put(little, 9.0, 3.0, 1500.0f);  // 1,000 per way: the robot's own best stands
  EXPECT_EQ(plan_with(before_best, little).decision, Decision::kBest);
  // No path back to either kept candidate: however much they promise, the reachable best.
  put(little, 9.0, 3.0, 200.0f);
  TopologicalMap walled(before_best);
  walled.add_scan(first);
  walled.add_scan(little);
  const Travel near_only = [](const Eigen::Vector2d& q) {
    return q.x() > 5.0 ? (q - Eigen::Vector2d(9.0, 0.0)).norm()
                       : std::numeric_limits<double>::infinity();
  };
  const Plan stay = walled.next(little, near_only);
  EXPECT_EQ(stay.decision, Decision::kBest);
  EXPECT_NEAR((stay.target - Eigen::Vector2d(9.0, 3.0)).norm(), 0.0, 0.1);
  // ... and from a dead end the nearest of them by the line, scored nothing, for the loop to
  // reject.
  PlannerConfig by_worth = worth;
  TopologicalMap dead(by_worth);
  dead.add_scan(first);
  dead.add_scan(second);
  const Plan blind = dead.next(second, near_only);
  EXPECT_EQ(blind.decision, Decision::kGoBack);
  EXPECT_NEAR((blind.target - Eigen::Vector2d(0.0, -3.0)).norm(), 0.0, 0.1);
  EXPECT_EQ(blind.score, 0.0);
}

// A saturated gain in equation 3: above it every position is worth the same, the nearest wins.
TEST(NextPosition, ASaturatedGainLetsTheNearerPositionWin) {
  HexMap m = flat_map({0, 0});
  put(m, 3.0, 0.0, 1000.0f);
  put(m, 0.0, 6.0, 1400.0f);  // 700 against 667 per way: the far one, unsaturated
  PlannerConfig c;
  TopologicalMap plain(c);
  plain.add_scan(m);
  EXPECT_NEAR((plain.next(m).target - Eigen::Vector2d(0.0, 6.0)).norm(), 0.0, 0.1);
  c.gain_saturation = 800.0;  // 533 against 400
  TopologicalMap saturated(c);
  saturated.add_scan(m);
  const Plan p = saturated.next(m);
  EXPECT_NEAR((p.target - Eigen::Vector2d(3.0, 0.0)).norm(), 0.0, 0.1);
  EXPECT_NEAR(p.gain, 1000.0, 1e-3);  // the gain itself is not limited
}

// Exploration before detail: while a position with explore_gain is left, here or kept by an open
// tree, the smaller ones are passed over; they are taken once none is left.
TEST(NextPosition, ExploresBeforeDetail) {
  HexMap m = flat_map({0, 0});
  put(m, 3.0, 0.0, 300.0f);    // a corner: gain 300
  put(m, -8.0, 0.0, 1000.0f);  // a room: R(8 m) = 0.75, gain 750
  PlannerConfig c;
  // NBVP's weight: 300 * e^-1.5 = 67 against 750 * e^-4 = 14, the corner first (by the gain per
  // time the room would win: 200 against 321).
  c.way_decay_per_m = 0.5;
  PlannerConfig explore = c;
  explore.explore_gain = 700.0;
  const auto plan_with = [](const PlannerConfig& config, const HexMap& map) {
    TopologicalMap topo(config);
    topo.add_scan(map);
    return topo.next(map);
  };
  const Plan plain = plan_with(c, m);
  EXPECT_NEAR((plain.target - Eigen::Vector2d(3.0, 0.0)).norm(), 0.0, 0.1);
  EXPECT_FALSE(plain.exploring);
  const Plan first = plan_with(explore, m);
  EXPECT_EQ(first.decision, Decision::kBest);
  EXPECT_TRUE(first.exploring);
  EXPECT_NEAR((first.target - Eigen::Vector2d(-8.0, 0.0)).norm(), 0.0, 0.1);
  EXPECT_NEAR(first.gain, 750.0, 1e-3);
  explore.explore_gain = 800.0;  // nothing worth it left: the corner
  const Plan detail = plan_with(explore, m);
  EXPECT_FALSE(detail.exploring);
  EXPECT_NEAR((detail.target - Eigen::Vector2d(3.0, 0.0)).norm(), 0.0, 0.1);

  // Going back from a dead end at (9, 0) (both of node 0's candidates beyond max_range_m): to the
  // nearest kept candidate (south, 400) unless one worth explore_gain now is left (north, 1000 in
  // the latest map).
  HexMap start = flat_map({0, 0});
  put(start, 0.0, 4.0, 2000.0f);
  put(start, 0.0, -3.0, 400.0f);
  HexMap end = flat_map({9.0, 0.0});
  put(end, 0.0, 4.0, 1000.0f);
  put(end, 0.0, -3.0, 400.0f);
  const auto back_with = [&](const PlannerConfig& config) {
    return plan_after(config, start, end);
  };
  PlannerConfig nearest;
  nearest.max_range_m = 9.0;
  const Plan south = back_with(nearest);
  EXPECT_EQ(south.decision, Decision::kGoBack);
  EXPECT_NEAR((south.target - Eigen::Vector2d(0.0, -3.0)).norm(), 0.0, 0.1);
  nearest.explore_gain = 900.0;
  const Plan north = back_with(nearest);
  EXPECT_EQ(north.decision, Decision::kGoBack);
  EXPECT_TRUE(north.exploring);
  EXPECT_NEAR((north.target - Eigen::Vector2d(0.0, 4.0)).norm(), 0.0, 0.1);
  // No path north: exploring does not hold the robot to it.
  const Travel no_north = [](const Eigen::Vector2d& p) {
    return p.y() > 1.0 ? std::numeric_limits<double>::infinity() : std::hypot(p.x() - 9.0, p.y());
  };
  TopologicalMap blocked(nearest);
  blocked.add_scan(start);
  blocked.add_scan(end);
  const Plan around = blocked.next(end, no_north);
  EXPECT_FALSE(around.exploring);
  EXPECT_NEAR((around.target - Eigen::Vector2d(0.0, -3.0)).norm(), 0.0, 0.1);
  nearest.explore_gain = 1100.0;  // north kept 2000, but the latest map shows 1000 left
  EXPECT_NEAR((back_with(nearest).target - Eigen::Vector2d(0.0, -3.0)).norm(), 0.0, 0.1);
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
