// World's pure queries: floor_z (later regions win, 0 outside) and person_at (walking the path at
// its speed from start_s, looping or back and forth).
#include "yawscan/sim/world/world.hpp"

#include <gtest/gtest.h>

namespace yawscan::sim::world {
namespace {

FloorRegion rect(double x0, double y0, double x1, double y1, double z) {
  FloorRegion f;
  f.polygon = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  f.z_m = z;
  return f;
}

void expect_at(const Eigen::Vector2d& p, double x, double y) {
  EXPECT_NEAR(p.x(), x, 1e-9);
  EXPECT_NEAR(p.y(), y, 1e-9);
}

TEST(WorldFloor, IsZeroOutsideEveryRegion) {
  World w;
  w.floors.push_back(rect(0, 0, 2, 2, 0.12));
  EXPECT_DOUBLE_EQ(w.floor_z({3.0, 1.0}), 0.0);
  EXPECT_DOUBLE_EQ(w.floor_z({-0.1, 1.0}), 0.0);
  EXPECT_DOUBLE_EQ(World{}.floor_z({0.0, 0.0}), 0.0);
}

TEST(WorldFloor, IsTheRegionsHeightInside) {
  World w;
  w.floors.push_back(rect(0, 0, 2, 2, 0.12));
  w.floors.push_back(rect(5, 0, 7, 2, -0.08));
  EXPECT_DOUBLE_EQ(w.floor_z({1.0, 1.0}), 0.12);
  EXPECT_DOUBLE_EQ(w.floor_z({6.0, 0.5}), -0.08);
}

TEST(WorldFloor, LaterRegionWinsWhereTheyOverlap) {
  World w;
  w.floors.push_back(rect(0, 0, 4, 4, 0.10));
  w.floors.push_back(rect(1, 1, 2, 2, 0.25));
  EXPECT_DOUBLE_EQ(w.floor_z({1.5, 1.5}), 0.25);
  EXPECT_DOUBLE_EQ(w.floor_z({3.0, 3.0}), 0.10);
}

TEST(WorldFloor, FollowsANonConvexPolygon) {
  World w;
  FloorRegion l;  // an L: the square 0..2 minus its top-right quarter
  l.polygon = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  l.z_m = 0.15;
  w.floors.push_back(l);
  EXPECT_DOUBLE_EQ(w.floor_z({0.5, 1.5}), 0.15);
  EXPECT_DOUBLE_EQ(w.floor_z({1.5, 0.5}), 0.15);
  EXPECT_DOUBLE_EQ(w.floor_z({1.5, 1.5}), 0.0);
}

World walker(bool loop) {
  World w;
  Person p;
  p.path = {{0, 0}, {4, 0}, {4, 3}};  // 4 m east, 3 m north; closing leg 5 m
  p.speed_m_s = 1.0;
  p.start_s = 2.0;
  p.loop = loop;
  w.people.push_back(p);
  return w;
}

TEST(WorldPerson, StandsAtTheFirstPointBeforeStarting) {
  const World w = walker(true);
  expect_at(w.person_at(0, 0.0), 0, 0);
  expect_at(w.person_at(0, 1.99), 0, 0);
  expect_at(w.person_at(0, 2.0), 0, 0);
}

TEST(WorldPerson, WalksThePathAtItsSpeed) {
  const World w = walker(true);
  expect_at(w.person_at(0, 3.0), 1, 0);
  expect_at(w.person_at(0, 6.0), 4, 0);
  expect_at(w.person_at(0, 7.5), 4, 1.5);
}

TEST(WorldPerson, LoopingPathClosesAndRepeats) {
  const World w = walker(true);
  // 7 m out, then the 5 m closing leg from (4, 3) back to (0, 0): after 9.5 m it is half-way.
  expect_at(w.person_at(0, 2.0 + 9.5), 2.0, 1.5);
  expect_at(w.person_at(0, 2.0 + 12.0 + 1.0), 1, 0);  // one 12 m lap later
}

TEST(WorldPerson, BackAndForthPathTurnsAtTheEnd) {
  const World w = walker(false);
  expect_at(w.person_at(0, 2.0 + 7.0), 4, 3);   // the far end
  expect_at(w.person_at(0, 2.0 + 8.0), 4, 2);   // walking back
  expect_at(w.person_at(0, 2.0 + 13.0), 1, 0);  // 6 m back: 1 m short of the start
  expect_at(w.person_at(0, 2.0 + 14.0), 0, 0);  // home
  expect_at(w.person_at(0, 2.0 + 15.0), 1, 0);  // and out again
}

TEST(WorldPerson, SpeedScalesTheWalk) {
  World w = walker(true);
  w.people[0].speed_m_s = 1.5;
  expect_at(w.person_at(0, 4.0), 3, 0);
}

TEST(WorldPerson, IsDeterministic) {
  const World w = walker(true);
  for (double t = 0.0; t < 40.0; t += 0.37) {
    EXPECT_EQ(w.person_at(0, t), w.person_at(0, t)) << t;
  }
}

TEST(WorldPerson, UnknownIndexIsTheOrigin) {
  const World w = walker(true);
  expect_at(w.person_at(5, 3.0), 0, 0);
}

}  // namespace
}  // namespace yawscan::sim::world
