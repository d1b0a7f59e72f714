// World files: what the loader builds from each key (furniture expanded, degrees converted,
// defaults), what it refuses (each problem as FILE:LINE:COL: key.path: reason, all of them), and
// how shipped worlds are found by name.
#include "yawscan/sim/world/world_loader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

namespace yawscan::sim::world {
namespace {

using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kPi = std::numbers::pi;

World load_ok(const std::string& yaml) {
  auto w = load_world_text(yaml, "w.yaml");
  EXPECT_TRUE(w.has_value()) << (w ? "" : w.error().message);
  return w ? *w : World{};
}

// The refusal's lines, one problem each.
std::vector<std::string> problems(const std::string& yaml) {
  auto w = load_world_text(yaml, "w.yaml");
  EXPECT_FALSE(w.has_value()) << "accepted:\n" << yaml;
  if (w) return {};
  std::vector<std::string> lines;
  std::istringstream in(w.error().message);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

const char* kRoom = R"(walls:
  - points: [[0, 0], [4, 0], [4, 3], [0, 3]]
    closed: true
)";

// --- what the loader builds -------------------------------------------------------------------

TEST(WorldLoader, MinimalRoomLoadsWithDefaults) {
  const World w = load_ok(kRoom);
  EXPECT_EQ(w.name, "w");  // the file's stem when `name` is absent
  ASSERT_EQ(w.materials.size(), 1u);
  EXPECT_EQ(w.materials[0].name, "default");
  EXPECT_DOUBLE_EQ(w.materials[0].reflectivity, 0.5);
  ASSERT_EQ(w.walls.size(), 1u);
  const Wall& wall = w.walls[0];
  ASSERT_EQ(wall.polyline.size(), 5u);  // closed: the first point repeated at the end
  EXPECT_EQ(wall.polyline.back(), wall.polyline.front());
  EXPECT_DOUBLE_EQ(wall.height_m, 2.5);
  EXPECT_DOUBLE_EQ(wall.thickness_m, 0.1);
  EXPECT_FALSE(w.ceiling_z_m.has_value());
  EXPECT_TRUE(w.route.waypoints.empty());
}

TEST(WorldLoader, MaterialsAreReferencedByName) {
  const World w = load_ok(R"(
materials: {plaster: 0.7, steel: {reflectivity: 0.3}, default: 0.6}
wall_defaults: {material: plaster, height: 3.0}
walls:
  - points: [[0, 0], [1, 0]]
  - points: [[0, 1], [1, 1]]
    material: steel
)");
  ASSERT_EQ(w.materials.size(), 3u);
  EXPECT_DOUBLE_EQ(w.materials[0].reflectivity, 0.6);  // `default` retuned, still first
  EXPECT_EQ(w.materials[1].name, "plaster");
  EXPECT_EQ(w.walls[0].material, 1);
  EXPECT_DOUBLE_EQ(w.walls[0].height_m, 3.0);
  EXPECT_EQ(w.walls[1].material, 2);
  EXPECT_DOUBLE_EQ(w.materials[2].reflectivity, 0.3);
}

TEST(WorldLoader, OpeningsKeepTheirKindsDefaults) {
  const World w = load_ok(R"(
walls:
  - points: [[0, 0], [10, 0]]
    height: 2.6
    openings:
      - window: {along: 6.0}
      - door: {along: 1.0}
)");
  const auto& o = w.walls[0].openings;
  ASSERT_EQ(o.size(), 2u);  // sorted along the wall
  EXPECT_DOUBLE_EQ(o[0].along_m, 1.0);
  EXPECT_DOUBLE_EQ(o[0].width_m, 0.9);
  EXPECT_DOUBLE_EQ(o[0].sill_m, 0.0);
  EXPECT_DOUBLE_EQ(o[0].head_m, 2.0);
  EXPECT_DOUBLE_EQ(o[1].along_m, 6.0);
  EXPECT_DOUBLE_EQ(o[1].width_m, 1.2);
  EXPECT_DOUBLE_EQ(o[1].sill_m, 0.9);
  EXPECT_DOUBLE_EQ(o[1].head_m, 2.1);
}

TEST(WorldLoader, BoxesStandOnTheFloorUnderThemAndTurnByDegrees) {
  const World w = load_ok(R"(
floors:
  - {rect: [0, 0, 2, 2], z: 0.12}
boxes:
  - {at: [1, 1], size: [0.6, 0.4, 0.8], yaw_deg: 90}
  - {at: [3, 1], size: [0.6, 0.4, 0.8], base_z: 1.5}
)");
  ASSERT_EQ(w.boxes.size(), 2u);
  EXPECT_EQ(w.boxes[0].base_center, Eigen::Vector3d(1, 1, 0.12));
  EXPECT_NEAR(w.boxes[0].yaw_rad, kPi / 2, 1e-12);
  EXPECT_EQ(w.boxes[1].base_center, Eigen::Vector3d(3, 1, 1.5));
}

TEST(WorldLoader, PillarsReachTheCeilingAndPipesRunFromTo) {
  const World w = load_ok(R"(
ceiling_z: 3.0
floors: [{rect: [0, 0, 5, 5], z: 0.2}]
cylinders:
  - pillar: {at: [1, 1], radius: 0.2}
  - pillar: {at: [9, 9], radius: 0.1, height: 1.0}
  - pipe: {from: [0, 0.3, 2.5], to: [4, 0.3, 2.5], radius: 0.05}
)");
  ASSERT_EQ(w.cylinders.size(), 3u);
  EXPECT_EQ(w.cylinders[0].start, Eigen::Vector3d(1, 1, 0.2));
  EXPECT_EQ(w.cylinders[0].axis, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(w.cylinders[0].length_m, 2.8, 1e-12);
  EXPECT_DOUBLE_EQ(w.cylinders[1].length_m, 1.0);
  EXPECT_EQ(w.cylinders[1].start.z(), 0.0);  // outside the raised floor
  EXPECT_EQ(w.cylinders[2].start, Eigen::Vector3d(0, 0.3, 2.5));
  EXPECT_EQ(w.cylinders[2].axis, Eigen::Vector3d::UnitX());
  EXPECT_DOUBLE_EQ(w.cylinders[2].length_m, 4.0);
  EXPECT_DOUBLE_EQ(w.cylinders[2].radius_m, 0.05);
}

TEST(WorldLoader, TableIsATopOnFourLegsAtItsCorners) {
  const World w = load_ok("furniture:\n  - table: {at: [2, 1], size: [1.2, 0.8, 0.75]}\n");
  ASSERT_EQ(w.boxes.size(), 5u);
  const Box& top = w.boxes[0];
  EXPECT_NEAR(top.base_center.z(), 0.71, 1e-12);
  EXPECT_EQ(top.size, Eigen::Vector3d(1.2, 0.8, 0.04));
  for (std::size_t i = 1; i < 5; ++i) {
    const Box& leg = w.boxes[i];
    EXPECT_DOUBLE_EQ(leg.base_center.z(), 0.0);
    EXPECT_NEAR(leg.size.z(), 0.71, 1e-12);
    EXPECT_NEAR(std::abs(leg.base_center.x() - 2.0), 0.57, 1e-12) << i;  // (1.2 - 0.06) / 2
    EXPECT_NEAR(std::abs(leg.base_center.y() - 1.0), 0.37, 1e-12) << i;
  }
}

TEST(WorldLoader, FurnitureTurnsAsAWhole) {
  const World w = load_ok("furniture:\n  - table: {at: [0, 0], size: [2, 1, 1], yaw_deg: 90}\n");
  ASSERT_EQ(w.boxes.size(), 5u);
  for (const Box& b : w.boxes) {
    EXPECT_NEAR(b.yaw_rad, kPi / 2, 1e-12);
    if (&b == &w.boxes[0]) continue;
    // Legs 0.94 m along the length, now along y; 0.44 m along the depth, now along x.
    EXPECT_NEAR(std::abs(b.base_center.x()), 0.47, 1e-9);
    EXPECT_NEAR(std::abs(b.base_center.y()), 0.97, 1e-9);
  }
}

TEST(WorldLoader, DeskChairAndShelfExpandIntoTheirParts) {
  const World w = load_ok(R"(
furniture:
  - desk: {at: [0, 0]}
  - chair: {at: [3, 0]}
  - shelf: {at: [6, 0], boards: 5}
  - shelf: {at: [9, 0], boards: 3, back: true}
  - desk: {at: [12, 0], panel: 0}
)");
  // desk: top, 4 legs, panel; chair: 4 legs, seat, back; shelf: 4 posts + boards (+ back).
  EXPECT_EQ(w.boxes.size(), 6u + 6u + 9u + 8u + 5u);
  // The chair's backrest is at its +y side, between the seat and the top at 0.9 m.
  const Box& back = w.boxes[11];
  EXPECT_GT(back.base_center.y(), 0.15);
  EXPECT_NEAR(back.base_center.z() + back.size.z(), 0.9, 1e-12);
  // The shelf's top board is flush with its height.
  const Box& top_board = w.boxes[12 + 4 + 4];
  EXPECT_NEAR(top_board.base_center.z() + top_board.size.z(), 1.8, 1e-12);
}

TEST(WorldLoader, PeopleAndRobotRouteReadDegreesAndDefaults) {
  const World w = load_ok(R"(
people:
  - path: [[0, 0], [3, 0]]
  - path: [[0, 1], [3, 1], [0, 1]]
    speed_m_s: 1.5
    start_s: 4
    loop: true
robot:
  start: [1, 2, 90]
  route:
    speed_m_s: 0.3
    turn_rate_deg_s: 45
    loop: true
    waypoints:
      - [2, 2]
      - {at: [3, 2], stop_s: 5}
)");
  ASSERT_EQ(w.people.size(), 2u);
  EXPECT_DOUBLE_EQ(w.people[0].speed_m_s, 1.2);
  EXPECT_TRUE(w.people[0].loop);
  EXPECT_EQ(w.people[1].path.size(), 2u);  // a looping path's repeated first point is dropped
  EXPECT_DOUBLE_EQ(w.people[1].start_s, 4.0);
  EXPECT_NEAR(w.start.z(), kPi / 2, 1e-12);
  EXPECT_EQ(w.start.head<2>(), Eigen::Vector2d(1, 2));
  EXPECT_DOUBLE_EQ(w.route.speed_m_s, 0.3);
  EXPECT_NEAR(w.route.turn_rad_s, kPi / 4, 1e-12);
  EXPECT_TRUE(w.route.loop);
  ASSERT_EQ(w.route.waypoints.size(), 2u);
  EXPECT_DOUBLE_EQ(w.route.waypoints[0].stop_s, 0.0);
  EXPECT_EQ(w.route.waypoints[1].xy, Eigen::Vector2d(3, 2));
  EXPECT_DOUBLE_EQ(w.route.waypoints[1].stop_s, 5.0);
}

TEST(WorldLoader, ClockwiseFloorPolygonIsTurnedCounterClockwise) {
  const World w = load_ok("floors:\n  - {polygon: [[0, 0], [0, 2], [2, 2], [2, 0]], z: 0.1}\n");
  ASSERT_EQ(w.floors.size(), 1u);
  const auto& p = w.floors[0].polygon;
  double area2 = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    area2 += p[k].x() * p[(k + 1) % p.size()].y() - p[(k + 1) % p.size()].x() * p[k].y();
  }
  EXPECT_GT(area2, 0.0);
  EXPECT_DOUBLE_EQ(w.floor_z({1, 1}), 0.1);
}

// --- what it refuses --------------------------------------------------------------------------

TEST(WorldLoaderRefuses, UnknownKeyWithItsPlaceAndANearMiss) {
  EXPECT_THAT(problems("wals: []\n"),
              ElementsAre("w.yaml:1:1: wals: unknown key; did you mean 'walls'?"));
  EXPECT_THAT(problems("walls:\n  - points: [[0, 0], [1, 0]]\n    hieght: 2\n"),
              ElementsAre("w.yaml:3:5: walls[0].hieght: unknown key; did you mean 'height'?"));
}

TEST(WorldLoaderRefuses, UnknownKeyFarFromAnyListsTheKnownOnes) {
  EXPECT_THAT(problems("robot:\n  pose: [0, 0, 0]\n"),
              ElementsAre("w.yaml:2:3: robot.pose: unknown key; expected one of: start, route"));
}

TEST(WorldLoaderRefuses, WrongTypes) {
  EXPECT_THAT(problems("walls:\n  - points: [[0, 0], [1, 0]]\n    height: tall\n"),
              ElementsAre("w.yaml:3:13: walls[0].height: expected a finite number, got 'tall'"));
  EXPECT_THAT(problems("walls: {points: [[0, 0], [1, 0]]}\n"),
              ElementsAre("w.yaml:1:8: walls: expected a sequence, got a mapping"));
  EXPECT_THAT(problems("people:\n  - path: [[0, 0], [1, 0]]\n    loop: sometimes\n"),
              ElementsAre("w.yaml:3:11: people[0].loop: expected true or false, got 'sometimes'"));
  EXPECT_THAT(problems("walls:\n  - points: [[0, 0], [1, 0, 2]]\n"),
              ElementsAre("w.yaml:2:22: walls[0].points[1]: expected [x, y], got a sequence"));
}

TEST(WorldLoaderRefuses, NegativeSizes) {
  EXPECT_THAT(problems("boxes:\n  - {at: [0, 0], size: [1, -1, 1]}\n"),
              ElementsAre("w.yaml:2:28: boxes[0].size[1]: -1 must be > 0"));
  EXPECT_THAT(problems("walls:\n  - {points: [[0, 0], [1, 0]], thickness: -0.1}\n"),
              ElementsAre("w.yaml:2:43: walls[0].thickness: -0.1 must be within (0, 2]"));
  EXPECT_THAT(problems("cylinders:\n  - pillar: {at: [0, 0], radius: 0, height: 1}\n"),
              ElementsAre("w.yaml:2:34: cylinders[0].pillar.radius: 0 must be > 0"));
}

TEST(WorldLoaderRefuses, ReflectivityOutsideZeroToOne) {
  EXPECT_THAT(problems("materials:\n  shiny: 1.5\n  void: {reflectivity: -0.2}\n"),
              ElementsAre("w.yaml:2:10: materials.shiny: 1.5 must be within [0, 1]",
                          "w.yaml:3:24: materials.void.reflectivity: -0.2 must be within [0, 1]"));
}

TEST(WorldLoaderRefuses, PersonSpeedOutsideASaneRange) {
  EXPECT_THAT(problems("people:\n  - {path: [[0, 0], [1, 0]], speed_m_s: 5}\n"),
              ElementsAre("w.yaml:2:41: people[0].speed_m_s: 5 must be within [0.2, 2.5]"));
  EXPECT_THAT(problems("people:\n  - {path: [[0, 0], [1, 0]], speed_m_s: 0}\n"),
              ElementsAre(HasSubstr("people[0].speed_m_s: 0 must be within [0.2, 2.5]")));
}

TEST(WorldLoaderRefuses, OpeningBeyondItsWall) {
  EXPECT_THAT(problems("walls:\n  - points: [[0, 0], [4, 0]]\n    openings:\n"
                       "      - door: {along: 3.5, width: 0.9}\n"),
              ElementsAre("w.yaml:4:23: walls[0].openings[0].door.along: the opening ends at "
                          "4.4 m, beyond the wall's end at 4 m"));
}

TEST(WorldLoaderRefuses, OpeningAcrossACornerOverlappingOrAboveTheWall) {
  const auto p = problems(R"(walls:
  - points: [[0, 0], [4, 0], [4, 4]]
    height: 2.2
    openings:
      - door: {along: 3.5, width: 1.0}
      - window: {along: 1.0, width: 1.0}
      - window: {along: 1.5, width: 1.0}
      - door: {along: 5.0, head: 2.5}
      - window: {along: 6.0, width: 0.5, sill: 1.5, head: 1.0}
)");
  EXPECT_THAT(p, ElementsAre(HasSubstr("w.yaml:5:23: walls[0].openings[0].door.along: the "
                                       "opening crosses the wall's corner at 4 m"),
                             HasSubstr("w.yaml:7:25: walls[0].openings[2].window.along: overlaps "
                                       "the opening at 1..2 m"),
                             HasSubstr("w.yaml:8:34: walls[0].openings[3].door.head: 2.5 m is "
                                       "above the wall's top (height 2.2 m)"),
                             HasSubstr("w.yaml:9:48: walls[0].openings[4].window.sill: the sill "
                                       "(1.5 m) must be below the head (1 m)")));
}

TEST(WorldLoaderRefuses, PolylinesWithTooFewPoints) {
  EXPECT_THAT(problems("walls:\n  - points: [[0, 0]]\n"),
              ElementsAre("w.yaml:2:13: walls[0].points: a wall needs at least 2 points, got 1"));
  EXPECT_THAT(problems("walls:\n  - {points: [[0, 0], [1, 0]], closed: true}\n"),
              ElementsAre(HasSubstr("walls[0].points: a closed wall needs at least 3 points")));
  EXPECT_THAT(problems("people:\n  - path: [[1, 1]]\n"),
              ElementsAre(HasSubstr("people[0].path: a person's path needs at least 2 points")));
  EXPECT_THAT(problems("walls:\n  - points: [[0, 0], [0, 0], [1, 0]]\n"),
              ElementsAre("w.yaml:2:22: walls[0].points[1]: repeats the point before it"));
}

TEST(WorldLoaderRefuses, PolygonsWithTooFewPoints) {
  EXPECT_THAT(problems("floors:\n  - {polygon: [[0, 0], [1, 0]], z: 0.1}\n"),
              ElementsAre("w.yaml:2:15: floors[0].polygon: a polygon needs at least 3 points, "
                          "got 2"));
  EXPECT_THAT(problems("floors:\n  - {polygon: [[0, 0], [1, 0], [2, 0]]}\n"),
              ElementsAre(HasSubstr("floors[0]: the floor polygon has no area")));
}

TEST(WorldLoaderRefuses, UnknownMaterialName) {
  EXPECT_THAT(problems("materials: {plaster: 0.7}\n"
                       "walls:\n  - {points: [[0, 0], [1, 0]], material: plastr}\n"),
              ElementsAre(AllOf(StartsWith("w.yaml:3:42: walls[0].material: unknown material "
                                           "'plastr'; did you mean 'plaster'?"))));
}

TEST(WorldLoaderRefuses, UnknownKindsOfThings) {
  EXPECT_THAT(problems("cylinders:\n  - pilar: {at: [0, 0], radius: 0.1}\n"),
              ElementsAre("w.yaml:2:5: cylinders[0].pilar: unknown kind; did you mean 'pillar'?"));
  EXPECT_THAT(problems("furniture:\n  - sofa: {at: [0, 0]}\n"),
              ElementsAre("w.yaml:2:5: furniture[0].sofa: unknown kind; expected one of: table, "
                          "desk, chair, shelf"));
}

TEST(WorldLoaderRefuses, MissingRequiredKeys) {
  EXPECT_THAT(problems("boxes:\n  - {at: [0, 0]}\n"),
              ElementsAre(HasSubstr("w.yaml:2:5: boxes[0].size: missing")));
  EXPECT_THAT(problems("cylinders:\n  - pillar: {at: [0, 0], radius: 0.1}\n"),
              ElementsAre(HasSubstr("cylinders[0].pillar.height: missing; a pillar reaches the "
                                    "ceiling only when `ceiling_z` is set")));
  EXPECT_THAT(problems("walls:\n  - {height: 2}\n"),
              ElementsAre(HasSubstr("walls[0].points: missing")));
}

TEST(WorldLoaderRefuses, FurniturePartsThatDoNotFit) {
  EXPECT_THAT(problems("furniture:\n  - table: {at: [0, 0], size: [1, 1, 0.5], top: 0.6}\n"),
              ElementsAre(HasSubstr("furniture[0].table.top: 0.6 m must be less than the height")));
  EXPECT_THAT(problems("furniture:\n  - shelf: {at: [0, 0], boards: 0}\n"),
              ElementsAre(HasSubstr("furniture[0].shelf.boards: 0 must be within [1, 50]")));
}

TEST(WorldLoaderRefuses, DuplicateKeys) {
  EXPECT_THAT(problems("ceiling_z: 3\nceiling_z: 4\n"),
              ElementsAre("w.yaml:2:1: ceiling_z: duplicate key"));
}

TEST(WorldLoaderRefuses, EveryProblemNotJustTheFirstInFileOrder) {
  const auto p = problems(R"(materials: {glass: 2}
walls:
  - points: [[0, 0]]
boxes:
  - {at: [0, 0], size: [1, 1, 1], colour: red}
people:
  - {path: [[0, 0], [1, 0]], speed_m_s: 9}
)");
  ASSERT_EQ(p.size(), 4u);
  EXPECT_THAT(p[0], StartsWith("w.yaml:1:20: materials.glass:"));
  EXPECT_THAT(p[1], StartsWith("w.yaml:3:13: walls[0].points:"));
  EXPECT_THAT(p[2], StartsWith("w.yaml:5:35: boxes[0].colour: unknown key"));
  EXPECT_THAT(p[3], StartsWith("w.yaml:7:41: people[0].speed_m_s:"));
}

TEST(WorldLoaderRefuses, SyntaxErrorsAndWrongShapes) {
  auto w = load_world_text("walls: [[0, 0]\n", "s.yaml");
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().code, core::ErrorCode::kParse);
  EXPECT_THAT(w.error().message, AllOf(StartsWith("s.yaml:"), HasSubstr("YAML syntax error")));
  EXPECT_THAT(problems(""), ElementsAre(HasSubstr("w.yaml: the world is empty")));
  EXPECT_THAT(problems("- 1\n- 2\n"),
              ElementsAre(HasSubstr("w.yaml:1:1: the top level must be a mapping")));
}

TEST(WorldLoaderRefuses, MissingFileNamesIt) {
  auto w = load_world("/nonexistent/world.yaml");
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().code, core::ErrorCode::kNotFound);
  EXPECT_THAT(w.error().message, HasSubstr("/nonexistent/world.yaml"));
}

// --- finding worlds ---------------------------------------------------------------------------

class FindWorld : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* e = std::getenv("YAWSCAN_WORLDS")) saved_ = e;
    ::unsetenv("YAWSCAN_WORLDS");
  }
  void TearDown() override {
    if (saved_) {
      ::setenv("YAWSCAN_WORLDS", saved_->c_str(), 1);
    } else {
      ::unsetenv("YAWSCAN_WORLDS");
    }
  }
  std::optional<std::string> saved_;
};

TEST_F(FindWorld, ShippedNameResolvesToTheSourceTree) {
  EXPECT_EQ(find_world("office"), std::string(YAWSCAN_SOURCE_DIR) + "/config/worlds/office.yaml");
  EXPECT_EQ(find_world("box.yaml"), std::string(YAWSCAN_SOURCE_DIR) + "/config/worlds/box.yaml");
}

TEST_F(FindWorld, AFileIsItself) {
  const std::string file = std::string(YAWSCAN_SOURCE_DIR) + "/config/worlds/box.yaml";
  EXPECT_EQ(find_world(file), file);
}

TEST_F(FindWorld, EnvironmentDirComesFirst) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("yawscan_worlds_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "office.yaml") << kRoom;
  ::setenv("YAWSCAN_WORLDS", dir.c_str(), 1);
  EXPECT_EQ(find_world("office"), (dir / "office.yaml").string());
  EXPECT_EQ(world_search_dirs().front(), dir.string());
  auto w = load_named_world("office");
  ASSERT_TRUE(w) << w.error().message;
  EXPECT_EQ(w->walls.size(), 1u);  // the stand-in, not the shipped office
  fs::remove_all(dir);
}

TEST_F(FindWorld, UnknownNameIsReturnedAndRefusedWithTheShippedNames) {
  EXPECT_EQ(find_world("atlantis"), "atlantis");
  auto w = load_named_world("atlantis");
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().code, core::ErrorCode::kNotFound);
  EXPECT_THAT(w.error().message, AllOf(HasSubstr("no world 'atlantis'"), HasSubstr("config/worlds"),
                                       HasSubstr("bakery, box, corridor, office")));
}

TEST_F(FindWorld, AvailableWorldsListsTheShippedOnes) {
  const auto names = available_worlds();
  for (const char* n : {"bakery", "box", "corridor", "office"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
}

}  // namespace
}  // namespace yawscan::sim::world
