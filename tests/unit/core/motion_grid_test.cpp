// The mobility grid (core/reconstruct/motion_grid.hpp): hexahedral maps merged (blocked wins,
// movable over possibly movable over unseen), A* around a wall through its gap with straightened
// waypoints on free cells, no path into an enclosed space, a blocked goal reached within the
// tolerance, path lengths round the wall, a plan round the sonar's obstacles, the nearest frontier
// by path length, and the robot's own track kept free.
#include "yawscan/core/reconstruct/motion_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace yawscan::core::reconstruct {
namespace {

// A 10 x 10 m hexahedral map about (5, 5): all movable, with a wall at x = 5 except a gap at
// y 8..9, and the cells beyond x = 9 unseen.
HexMap walled_map() {
  HexMap m;
  m.size = 101;
  m.layers = 1;
  m.cell_m = 0.1;
  m.origin = Eigen::Vector2d(5, 5) - Eigen::Vector2d::Constant(50.5 * 0.1);
  m.scanner_cell = 50 * m.size + 50;
  const std::size_t cells = std::size_t(m.size) * std::size_t(m.size);
  m.motion.assign(cells, Motion::kMovable);
  m.blocked.assign(cells, 0);
  for (std::size_t c = 0; c < cells; ++c) {
    const Eigen::Vector2d p = m.centre(int(c));
    if (std::abs(p.x() - 5.0) < 0.35 && !(p.y() > 8.0 && p.y() < 9.0)) m.blocked[c] = 1;
    if (p.x() > 9.0) m.motion[c] = Motion::kImmovable;
    if (p.x() > 8.5 && p.x() <= 9.0) m.motion[c] = Motion::kPossiblyMovable;
  }
  return m;
}

TEST(MotionGrid, MergesHexMaps) {
  MotionGrid g({0, 0}, {10, 10}, 0.1);
  EXPECT_EQ(g.count(GridCell::kUnseen), std::size_t(100 * 100));
  g.merge(walled_map());
  EXPECT_EQ(g.at(g.cell_of({2, 2}) % g.width(), g.cell_of({2, 2}) / g.width()), GridCell::kFree);
  const int wall = g.cell_of({5.0, 3.0}), unsure = g.cell_of({8.7, 3.0}),
            unseen = g.cell_of({9.5, 3.0});
  EXPECT_EQ(g.at(wall % g.width(), wall / g.width()), GridCell::kBlocked);
  EXPECT_EQ(g.at(unsure % g.width(), unsure / g.width()), GridCell::kUnsure);
  EXPECT_EQ(g.at(unseen % g.width(), unseen / g.width()), GridCell::kUnseen);
  // A second map that finds the wall's cells movable does not clear them.
  HexMap open = walled_map();
  std::fill(open.blocked.begin(), open.blocked.end(), 0);
  g.merge(open);
  EXPECT_EQ(g.at(wall % g.width(), wall / g.width()), GridCell::kBlocked);
}

TEST(MotionGrid, PlansAroundTheWallThroughTheGap) {
  MotionGrid g({0, 0}, {10, 10}, 0.1);
  g.merge(walled_map());
  const auto path = g.path({2.0, 2.0}, {7.0, 2.0});
  ASSERT_TRUE(path);
  EXPECT_EQ(path->front(), Eigen::Vector2d(2.0, 2.0));
  EXPECT_LE((path->back() - Eigen::Vector2d(7.0, 2.0)).norm(), PathConfig{}.goal_tolerance_m);
  EXPECT_GE(path->size(), 3u);  // straightened: a few corners, not a cell chain
  EXPECT_LE(path->size(), 8u);
  double length = 0.0, top = 0.0;
  for (std::size_t i = 1; i < path->size(); ++i) {
    EXPECT_TRUE(g.line_free((*path)[i - 1], (*path)[i])) << i;
    length += ((*path)[i] - (*path)[i - 1]).norm();
    top = std::max(top, (*path)[i].y());
  }
  EXPECT_GT(top, 8.0);  // through the gap
  EXPECT_LT(length, 1.2 * (2.0 * std::hypot(3.0, 6.5)));
}

TEST(MotionGrid, NoPathIntoAnEnclosedSpaceAndBlockedGoalsWithinTolerance) {
  MotionGrid g({0, 0}, {10, 10}, 0.1);
  HexMap m = walled_map();
  for (std::size_t c = 0; c < m.blocked.size(); ++c) {
    const Eigen::Vector2d p = m.centre(int(c));
    if (std::abs(p.x() - 5.0) < 0.35) m.blocked[c] = 1;  // the gap closed
  }
  g.merge(m);
  EXPECT_FALSE(g.path({2.0, 2.0}, {7.0, 2.0}));
  // A goal on the wall: the path stops on a free cell within the tolerance.
  const auto near = g.path({2.0, 2.0}, {4.75, 2.0});
  ASSERT_TRUE(near);
  EXPECT_LE((near->back() - Eigen::Vector2d(4.75, 2.0)).norm(), PathConfig{}.goal_tolerance_m);
}

TEST(MotionGrid, PathLengthsGoRoundTheWallAndEndBesideABlockedGoal) {
  MotionGrid g({0, 0}, {10, 10}, 0.1);
  g.merge(walled_map());
  const std::vector<float> d = g.distances({2.0, 2.0});
  ASSERT_EQ(d.size(), std::size_t(g.width() * g.height()));
  EXPECT_FLOAT_EQ(d[std::size_t(g.cell_of({2.0, 2.0}))], 0.0f);
  // Free on the same side: about the straight line (8 neighbours: at most 8 % longer).
  const double same = g.travel(d, {4.0, 2.0}, 0.4);
  EXPECT_GE(same, 1.9);  // at most a cell short: path() may end at a free cell beside the goal
  EXPECT_LE(same, 2.0 * 1.09);
  // Behind the wall: through the gap at y 8..9, as the path.
  const double behind = g.travel(d, {7.0, 2.0}, 0.4);
  EXPECT_GT(behind, 2.0 * std::hypot(3.0, 6.0));
  EXPECT_LT(behind, 1.2 * 2.0 * std::hypot(3.0, 6.5));
  // A goal on the wall: the nearest free cell within the tolerance, plus the gap (from the start
  // cell's centre, 2.05).
  const double on_wall = g.travel(d, {4.75, 2.0}, 0.4);
  EXPECT_GT(on_wall, 2.65);
  EXPECT_LT(on_wall, 2.8);
  // Unseen space, beyond the tolerance of any free cell, and outside the grid: no path.
  EXPECT_TRUE(std::isinf(g.travel(d, {9.8, 2.0}, 0.4)));
  EXPECT_TRUE(std::isinf(g.travel(d, {5.0, 2.0}, 0.1)));
  EXPECT_TRUE(std::isinf(g.travel(d, {20.0, 2.0}, 0.4)));
  EXPECT_TRUE(std::isinf(d[std::size_t(g.cell_of({9.5, 2.0}))]));
  // A free cell no path reaches (amid the unsure band) still ends beside a reached one, as path().
  g.mark_free({8.75, 2.05}, 0.05);
  const std::vector<float> again = g.distances({2.0, 2.0});
  EXPECT_TRUE(std::isinf(again[std::size_t(g.cell_of({8.75, 2.05}))]));
  const double island = g.travel(again, {8.75, 2.05}, 0.4);
  EXPECT_GT(island, 2.0 * std::hypot(3.0, 6.0) + 0.25);  // round the wall, as behind it
  EXPECT_LT(island, 1.2 * 2.0 * std::hypot(3.5, 6.5) + 0.35);
  EXPECT_TRUE(g.path({2.0, 2.0}, {8.75, 2.05}));
}

// What the sonar saw in the way, for one plan: a path round it where there is room, none where it
// fills the gap; the grid itself unchanged.
TEST(MotionGrid, PlansRoundObstaclesForOnePlan) {
  MotionGrid g({0, 0}, {10, 10}, 0.1);
  g.merge(walled_map());
  const auto direct = g.path({2.0, 2.0}, {2.0, 6.0});
  ASSERT_TRUE(direct);
  ASSERT_EQ(direct->size(), 2u);  // a straight line up the open side
  const MotionGrid round = g.with_obstacles({{2.0, 4.0}}, 0.4);
  const int at = round.cell_of({2.0, 4.0});
  EXPECT_EQ(round.at(at % round.width(), at / round.width()), GridCell::kBlocked);
  EXPECT_EQ(g.at(at % g.width(), at / g.width()), GridCell::kFree);
  const auto detour = round.path({2.0, 2.0}, {2.0, 6.0});
  ASSERT_TRUE(detour);
  EXPECT_GT(detour->size(), 2u);
  for (std::size_t i = 0; i + 1 < detour->size(); ++i) {  // every leg clear of the obstacle
    const Eigen::Vector2d a = (*detour)[i], b = (*detour)[i + 1], o(2.0, 4.0);
    const double s = std::clamp((o - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    EXPECT_GT((a + s * (b - a) - o).norm(), 0.4 - 0.1) << i;
  }
  // Someone standing in the wall's gap: no way to the other side.
  EXPECT_TRUE(g.path({2.0, 8.5}, {7.0, 8.5}));
  EXPECT_FALSE(g.with_obstacles({{5.0, 8.5}}, 0.55).path({2.0, 8.5}, {7.0, 8.5}));
}

TEST(MotionGrid, FindsTheNearestFrontierByPathLength) {
  MotionGrid g({0, 0}, {10, 10}, 0.1);
  g.merge(walled_map());
  // The only frontier: free cells beside the unsure band at x 8.5 .. 9, reached via the gap.
  const auto f = g.nearest_frontier({2.0, 2.0}, {});
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->x(), 8.45, 0.1);
  EXPECT_GT(f->y(), 6.5);  // the nearest by path: close to the gap, not straight across
  // Visited there: the next one is elsewhere along the band.
  const auto g2 = g.nearest_frontier({2.0, 2.0}, {*f});
  ASSERT_TRUE(g2);
  EXPECT_GT((*g2 - *f).norm(), FrontierConfig{}.repeat_radius_m - 1e-9);
}

// The robot drove under a table that its earlier scans saw only edge-on: a later map finds the
// whole neighbourhood blocked. Its track and footprint stay free, so the way out stays open, and
// the track is 4-connected (A* does not cut corners) even where it runs diagonally.
TEST(MotionGrid, TheDrivenTrackStaysFreeWhateverLaterMapsSay) {
  MotionGrid g({0, 0}, {10, 10}, 0.1);
  g.merge(walled_map());
  const Eigen::Vector2d outside(2.0, 2.0), under(3.33, 3.17);
  g.mark_track(outside, under);
  g.mark_free(under, 0.3);
  HexMap table = walled_map();
  for (std::size_t c = 0; c < table.blocked.size(); ++c)
    if ((table.centre(int(c)) - under).norm() < 1.5) table.blocked[c] = 1;
  g.merge(table);
  const int beside = g.cell_of({3.33, 2.5});
  EXPECT_EQ(g.at(beside % g.width(), beside / g.width()), GridCell::kBlocked);
  const auto out = g.path(under, {1.0, 1.0});
  ASSERT_TRUE(out);
  EXPECT_LE((out->back() - Eigen::Vector2d(1.0, 1.0)).norm(), PathConfig{}.goal_tolerance_m);
  // Without the track, the same map leaves no way out.
  MotionGrid h({0, 0}, {10, 10}, 0.1);
  h.merge(walled_map());
  h.mark_free(under, 0.3);
  h.merge(table);
  EXPECT_FALSE(h.path(under, {1.0, 1.0}));
}

}  // namespace
}  // namespace yawscan::core::reconstruct
