// The shipped worlds (config/worlds/): each loads, has what the issue asks of it, and is
// drivable: every route segment keeps >= 0.35 m from every wall (doors passable), box and pillar
// footprint in 2D, and every person's path stays inside the building, clear of walls and things.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "yawscan/sim/world/world_loader.hpp"

namespace yawscan::sim::world {
namespace {

using Eigen::Vector2d;

const std::string kWorlds = std::string(YAWSCAN_SOURCE_DIR) + "/config/worlds/";

World shipped(const std::string& name) {
  auto w = load_world(kWorlds + name + ".yaml");
  EXPECT_TRUE(w) << (w ? "" : w.error().message);
  return w ? *w : World{};
}

double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double point_segment(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

bool segments_cross(const Vector2d& a, const Vector2d& b, const Vector2d& c, const Vector2d& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

double segment_segment(const Vector2d& a, const Vector2d& b, const Vector2d& c, const Vector2d& d) {
  if (segments_cross(a, b, c, d)) return 0.0;
  return std::min({point_segment(a, c, d), point_segment(b, c, d), point_segment(c, a, b),
                   point_segment(d, a, b)});
}

// A 2D obstacle: a thick segment (wall piece, pipe), a convex polygon (box) or a disc (pillar).
struct Obstacle {
  std::string what;
  std::vector<Vector2d> polygon;  // box corners, counter-clockwise
  Vector2d a{0, 0}, b{0, 0};      // thick segment, or a disc when a == b
  double half_width = 0.0;
};

bool inside_convex(const std::vector<Vector2d>& poly, const Vector2d& p) {
  for (std::size_t k = 0; k < poly.size(); ++k) {
    if (cross(poly[(k + 1) % poly.size()] - poly[k], p - poly[k]) < 0) return false;
  }
  return true;
}

double distance(const Obstacle& o, const Vector2d& a, const Vector2d& b) {
  if (o.polygon.empty()) return segment_segment(a, b, o.a, o.b) - o.half_width;
  if (inside_convex(o.polygon, a) || inside_convex(o.polygon, b)) return 0.0;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < o.polygon.size(); ++k) {
    d = std::min(d, segment_segment(a, b, o.polygon[k], o.polygon[(k + 1) % o.polygon.size()]));
  }
  return d;
}

// The solid pieces of every wall, cutting out the openings that reach the floor (doors).
std::vector<Obstacle> wall_pieces(const World& w, bool cut_doors) {
  std::vector<Obstacle> out;
  for (std::size_t i = 0; i < w.walls.size(); ++i) {
    const Wall& wall = w.walls[i];
    double start = 0.0;
    for (std::size_t k = 0; k + 1 < wall.polyline.size(); ++k) {
      const Vector2d a = wall.polyline[k], b = wall.polyline[k + 1];
      const double length = (b - a).norm();
      auto at = [&](double s) -> Vector2d { return a + (b - a) * ((s - start) / length); };
      double from = start;
      for (const Opening& o : wall.openings) {
        if (!cut_doors || o.sill_m > 0.05) continue;
        const double lo = std::max(o.along_m, start),
                     hi = std::min(o.along_m + o.width_m, start + length);
        if (hi <= lo) continue;
        if (lo > from)
          out.push_back({"wall " + std::to_string(i), {}, at(from), at(lo), wall.thickness_m / 2});
        from = hi;
      }
      if (start + length > from) {
        out.push_back({"wall " + std::to_string(i), {}, at(from), b, wall.thickness_m / 2});
      }
      start += length;
    }
  }
  return out;
}

// Things below `below_m` above the floor under them, as 2D footprints.
std::vector<Obstacle> things(const World& w, double below_m) {
  std::vector<Obstacle> out;
  for (std::size_t i = 0; i < w.boxes.size(); ++i) {
    const Box& b = w.boxes[i];
    const Vector2d c = b.base_center.head<2>();
    if (b.base_center.z() - w.floor_z(c) >= below_m) continue;
    const double co = std::cos(b.yaw_rad), si = std::sin(b.yaw_rad);
    Obstacle o{"box " + std::to_string(i), {}, {}, {}, 0.0};
    for (const auto& [u, v] : {std::pair{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}}) {
      const double x = u * b.size.x() / 2, y = v * b.size.y() / 2;
      o.polygon.push_back(c + Vector2d(co * x - si * y, si * x + co * y));
    }
    out.push_back(o);
  }
  for (std::size_t i = 0; i < w.cylinders.size(); ++i) {
    const Cylinder& c = w.cylinders[i];
    const Eigen::Vector3d end = c.start + c.axis * c.length_m;
    const double low = std::min(c.start.z(), end.z()) - c.radius_m;
    if (low - w.floor_z(c.start.head<2>()) >= below_m) continue;
    out.push_back(
        {"cylinder " + std::to_string(i), {}, c.start.head<2>(), end.head<2>(), c.radius_m});
  }
  return out;
}

// Inside the building: within the walls' bounding box and walled in towards +-x and +-y.
bool enclosed(const World& w, const Vector2d& p) {
  for (const Vector2d& dir : {Vector2d(1, 0), Vector2d(-1, 0), Vector2d(0, 1), Vector2d(0, -1)}) {
    const Vector2d far = p + dir * 1000.0;
    bool hit = false;
    for (const Wall& wall : w.walls) {
      for (std::size_t k = 0; k + 1 < wall.polyline.size() && !hit; ++k) {
        hit = segments_cross(p, far, wall.polyline[k], wall.polyline[k + 1]);
      }
    }
    if (!hit) return false;
  }
  return true;
}

std::vector<std::pair<Vector2d, Vector2d>> route_segments(const World& w) {
  std::vector<std::pair<Vector2d, Vector2d>> out;
  Vector2d from = w.start.head<2>();
  for (const auto& wp : w.route.waypoints) {
    out.emplace_back(from, wp.xy);
    from = wp.xy;
  }
  if (w.route.loop && !w.route.waypoints.empty()) out.emplace_back(from, w.route.waypoints[0].xy);
  return out;
}

// The nearest any route segment comes to a wall piece (doors passable) or to a box or cylinder
// reaching below 1 m (the scanner's head), and what that is.
struct Nearest {
  double distance_m = std::numeric_limits<double>::infinity();
  std::string what;
  std::size_t segment = 0;
};
Nearest route_clearance(const World& w) {
  std::vector<Obstacle> obstacles = wall_pieces(w, true);
  const auto low = things(w, 1.0);
  obstacles.insert(obstacles.end(), low.begin(), low.end());
  const auto segments = route_segments(w);
  Nearest nearest;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    for (const Obstacle& o : obstacles) {
      const double d = distance(o, segments[s].first, segments[s].second);
      if (d < nearest.distance_m) nearest = {d, o.what, s};
    }
  }
  return nearest;
}

World room_with(const std::string& opening, const std::string& box) {
  auto w = load_world_text(R"(
walls:
  - points: [[0, 0], [4, 0], [4, 3], [0, 3]]
    closed: true
    openings: [)" + opening + R"(]
boxes: [)" + box + R"(]
robot:
  start: [2, 1.5, 0]
  route: {waypoints: [[2, -1]]}
)",
                           "clearance.yaml");
  EXPECT_TRUE(w) << w.error().message;
  return w ? *w : World{};
}

TEST(RouteClearance, DoorIsPassableAWindowIsNot) {
  const Nearest door = route_clearance(room_with("door: {along: 1.5, width: 1.0}", ""));
  EXPECT_NEAR(door.distance_m, 0.45, 1e-9);  // 0.5 m to the jambs' centrelines, less 0.05 m
  const Nearest window = route_clearance(room_with("window: {along: 1.5, width: 1.0}", ""));
  EXPECT_LE(window.distance_m, 0.0);  // through the wall
  EXPECT_EQ(window.what, "wall 0");
}

TEST(RouteClearance, SeesBoxesButNotWhatHangsAbove) {
  const std::string door = "door: {along: 1.5, width: 1.0}";
  EXPECT_EQ(route_clearance(room_with(door, "{at: [2, 0.8], size: [0.4, 0.4, 0.5]}")).what,
            "box 0");
  const Nearest beside =
      route_clearance(room_with(door, "{at: [2.6, 0.8], size: [0.4, 0.4, 0.5]}"));
  EXPECT_NEAR(beside.distance_m, 0.4, 1e-9);  // nearer than the door's jambs
  EXPECT_EQ(beside.what, "box 0");
  EXPECT_EQ(
      route_clearance(room_with(door, "{at: [2, 0.8], size: [0.4, 0.4, 0.5], base_z: 1.5}")).what,
      "wall 0");
}

TEST(DocsExample, LoadsAndIsDrivable) {
  std::ifstream in(std::string(YAWSCAN_SOURCE_DIR) + "/docs/worlds.md");
  std::stringstream doc;
  doc << in.rdbuf();
  const std::string text = doc.str();
  const std::size_t section = text.find("### An example");
  ASSERT_NE(section, std::string::npos);
  const std::size_t begin = text.find("```yaml\n", section);
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = text.find("```", begin + 8);
  ASSERT_NE(end, std::string::npos);
  auto w = load_world_text(text.substr(begin + 8, end - begin - 8), "docs/worlds.md example");
  ASSERT_TRUE(w) << w.error().message;
  EXPECT_EQ(w->name, "tiny");
  EXPECT_EQ(w->boxes.size(), 1u + 5u);  // the box and the table's top and legs
  EXPECT_DOUBLE_EQ(w->floor_z({5.5, 1.5}), 0.12);
  const Nearest n = route_clearance(*w);
  EXPECT_GE(n.distance_m, 0.35) << "segment " << n.segment << " passes " << n.what;
}

class ShippedWorld : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedWorld, LoadsWithARouteAndWalls) {
  const World w = shipped(GetParam());
  EXPECT_EQ(w.name, GetParam());
  EXPECT_FALSE(w.walls.empty());
  EXPECT_FALSE(w.route.waypoints.empty());
}

TEST_P(ShippedWorld, RouteKeepsClearOfWallsAndThings) {
  constexpr double kClearance = 0.35;  // the 0.8 x 0.6 m robot's half-width and a margin
  const World w = shipped(GetParam());
  const auto segments = route_segments(w);
  ASSERT_FALSE(segments.empty());
  for (std::size_t s = 0; s < segments.size(); ++s) {
    EXPECT_TRUE(enclosed(w, segments[s].first)) << "route segment " << s << " starts outside";
    EXPECT_TRUE(enclosed(w, segments[s].second)) << "route segment " << s << " ends outside";
  }
  const Nearest n = route_clearance(w);
  EXPECT_GE(n.distance_m, kClearance)
      << GetParam() << ": route segment " << n.segment << " ("
      << segments[n.segment].first.transpose() << " -> " << segments[n.segment].second.transpose()
      << ") passes " << n.distance_m << " m from " << n.what;
  std::printf("%s: the route keeps %.2f m from the nearest obstacle (%s)\n", GetParam().c_str(),
              n.distance_m, n.what.c_str());
}

TEST_P(ShippedWorld, PeopleWalkInsideTheBuildingClearOfWallsAndThings) {
  const World w = shipped(GetParam());
  std::vector<Obstacle> obstacles = wall_pieces(w, true);
  for (std::size_t i = 0; i < w.people.size(); ++i) {
    const Person& p = w.people[i];
    auto all = obstacles;
    const auto around = things(w, p.height_m);
    all.insert(all.end(), around.begin(), around.end());
    const std::size_t n = p.path.size();
    for (std::size_t k = 0; k < (p.loop ? n : n - 1); ++k) {
      const Vector2d a = p.path[k], b = p.path[(k + 1) % n];
      EXPECT_TRUE(enclosed(w, a)) << "person " << i << " point " << k << " is outside";
      for (const Obstacle& o : all) {
        const double d = distance(o, a, b);
        EXPECT_GE(d, p.radius_m) << GetParam() << ": person " << i << " leg " << k << " passes "
                                 << d << " m from " << o.what;
      }
    }
    EXPECT_GE(p.speed_m_s, 1.0);
    EXPECT_LE(p.speed_m_s, 1.5);
  }
}

INSTANTIATE_TEST_SUITE_P(Worlds, ShippedWorld,
                         ::testing::Values("box", "corridor", "office", "bakery"));

double extent(const World& w, int axis) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Wall& wall : w.walls) {
    for (const Vector2d& p : wall.polyline) {
      lo = std::min(lo, p[axis]);
      hi = std::max(hi, p[axis]);
    }
  }
  return hi - lo;
}

TEST(ShippedWorlds, BoxIsAFourByThreeRoom) {
  const World w = shipped("box");
  EXPECT_DOUBLE_EQ(extent(w, 0), 4.0);
  EXPECT_DOUBLE_EQ(extent(w, 1), 3.0);
  EXPECT_EQ(w.boxes.size(), 1u);
  EXPECT_EQ(w.cylinders.size(), 1u);
}

TEST(ShippedWorlds, CorridorIsLongWithDoors) {
  const World w = shipped("corridor");
  EXPECT_GE(extent(w, 0), 38.0);
  std::size_t doors = 0;
  for (const Wall& wall : w.walls) {
    for (const Opening& o : wall.openings) doors += o.sill_m == 0.0 ? 1 : 0;
  }
  EXPECT_GE(doors, 2u);
}

TEST(ShippedWorlds, OfficeIsTwentyByFifteenWithFurniture) {
  const World w = shipped("office");
  EXPECT_DOUBLE_EQ(extent(w, 0), 20.0);
  EXPECT_DOUBLE_EQ(extent(w, 1), 15.0);
  EXPECT_GE(w.boxes.size(), 100u);  // desks, chairs and shelves expand into many parts
  EXPECT_GE(w.route.waypoints.size(), 8u);
}

TEST(ShippedWorlds, BakeryHasStepsPipesAndSixPeople) {
  const World w = shipped("bakery");
  EXPECT_DOUBLE_EQ(extent(w, 0), 30.0);
  EXPECT_DOUBLE_EQ(extent(w, 1), 30.0);
  EXPECT_EQ(w.people.size(), 6u);
  std::size_t pipes = 0;
  for (const Cylinder& c : w.cylinders) pipes += std::abs(c.axis.z()) < 0.5 ? 1u : 0u;
  EXPECT_GE(pipes, 10u);
  // The route crosses steps of 0.08 .. 0.15 m between rooms.
  std::vector<double> steps;
  const auto segments = route_segments(w);
  for (const auto& [a, b] : segments) {
    double z = w.floor_z(a);
    for (int k = 1; k <= 200; ++k) {
      const double z2 = w.floor_z(a + (b - a) * (k / 200.0));
      if (std::abs(z2 - z) > 1e-9) steps.push_back(std::abs(z2 - z));
      z = z2;
    }
  }
  EXPECT_GE(steps.size(), 4u);
  for (double s : steps) {
    EXPECT_GE(s, 0.08 - 1e-9);
    EXPECT_LE(s, 0.15 + 1e-9);
  }
}

}  // namespace
}  // namespace yawscan::sim::world
