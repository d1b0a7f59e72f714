// 2D map scoring: walls.json as the simulator writes it, the walls' outline in plan, what a
// trajectory can observe (walls occlude, range limits), coverage / spurious / endpoint figures of
// maps made up from the true faces, and path errors and NEES against a synthetic trajectory.
#include "yawscan/eval/map2d_eval.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <numbers>
#include <optional>
#include <string>

#include "yawscan/drivers/file_io.hpp"
#include "yawscan/sim/world/ground_truth_files.hpp"
#include "yawscan/sim/world/mesh.hpp"
#include "yawscan/sim/world/world_loader.hpp"

namespace yawscan::eval {
namespace {

namespace fs = std::filesystem;
using core::map2d::LineMap;
using core::map2d::MapFeature;
using core::map2d::PathPose;
using core::map2d::Pose2;
using Eigen::Vector2d;

TrueWalls walls_of(const std::string& yaml) {
  auto w = sim::world::load_world_text(yaml, "test.yaml");
  EXPECT_TRUE(w) << w.error().message;
  if (!w) return {};
  auto walls = parse_walls_json(sim::world::walls_json(*w), "walls.json");
  EXPECT_TRUE(walls) << walls.error().message;
  return walls ? *walls : TrueWalls{};
}

// A 4 x 3 m room (centreline), walls 0.1 m thick: inside 3.9 x 2.9 m.
const char* const kRoom = R"(
name: room
walls:
  - points: [[0, 0], [4, 0], [4, 3], [0, 3]]
    closed: true
    thickness: 0.1
    height: 2.5
)";
constexpr double kRoomInside = 2.0 * (3.9 + 2.9);

core::MonoTime at_s(double s) { return core::mono_from_ns(std::llround(s * 1e9)); }

// A trajectory through `poses` (x, y, yaw), one sample every 10 ms from t0_s, linear in between.
// With a scanner height, the scanner stands that high above the base (x_m, y_m, z_m).
Trajectory trajectory_through(const std::vector<Pose2>& poses, double t0_s = 100.0,
                              double seconds_per_leg = 2.0,
                              std::optional<double> scanner_height_m = std::nullopt) {
  std::vector<TrajectorySample> samples;
  const int per_leg = static_cast<int>(std::lround(seconds_per_leg / 0.01));
  for (std::size_t i = 0; i + 1 < poses.size(); ++i) {
    for (int k = 0; k < per_leg || (i + 2 == poses.size() && k == per_leg); ++k) {
      const double f = static_cast<double>(k) / per_leg;
      const Pose2& a = poses[i];
      const Pose2& b = poses[i + 1];
      const double t = t0_s + seconds_per_leg * (static_cast<double>(i) + f);
      TrajectorySample s;
      s.time = at_s(t);
      s.t = SimTime(t - t0_s);
      s.base.time = s.time;
      s.base.translation = {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), 0.0};
      s.base.rotation = Eigen::Quaterniond(
          Eigen::AngleAxisd(a.yaw + f * (b.yaw - a.yaw), Eigen::Vector3d::UnitZ()));
      if (scanner_height_m) {
        s.scanner = s.base.translation + Eigen::Vector3d(0.0, 0.0, *scanner_height_m);
      }
      samples.push_back(s);
    }
  }
  return Trajectory(std::move(samples));
}

// The trajectory's true pose at t (as Pose2).
Pose2 true_pose(const Trajectory& t, double s) {
  const auto p = t.base_pose_at(at_s(s));
  EXPECT_TRUE(p);
  const Eigen::Matrix3d r = p->rotation.toRotationMatrix();
  return {p->translation.x(), p->translation.y(), std::atan2(r(1, 0), r(0, 0))};
}

MapFeature feature(const Vector2d& a, const Vector2d& b) {
  MapFeature f;
  const Vector2d m = 0.5 * (a + b);
  const Vector2d d = b - a;
  f.frame = {m.x(), m.y(), std::atan2(d.y(), d.x())};
  f.s0 = -0.5 * d.norm();
  f.s1 = 0.5 * d.norm();
  return f;
}

// A map whose segments are exactly the given faces (reveals left out), moved by `shift`.
LineMap map_of(const std::vector<WallFace>& faces, const Vector2d& shift = Vector2d::Zero(),
               const std::function<bool(const WallFace&)>& keep = nullptr) {
  LineMap m;
  for (const WallFace& f : faces) {
    if (f.reveal || (keep && !keep(f))) continue;
    m.features.push_back(feature(f.a + shift, f.b + shift));
  }
  return m;
}

// A path pose at t whose estimate and odometry are the truth there.
PathPose exact_pose(const Trajectory& t, double s) {
  PathPose p;
  p.time = at_s(s);
  p.estimate = true_pose(t, s);
  p.odometry = p.estimate;
  p.cov = Eigen::Matrix3d::Identity() * 0.01;
  return p;
}

// The room with the robot standing in its middle.
struct RoomCase {
  Map2dTruth truth;
  RoomCase() {
    truth.walls = walls_of(kRoom);
    truth.trajectory = trajectory_through({{2.0, 1.5, 0.0}, {2.2, 1.5, 0.0}});
  }
  LineMap map(const Vector2d& shift = Vector2d::Zero()) const {
    const Map2dEvaluator ev(truth);
    LineMap m = map_of(ev.faces(), shift, [](const WallFace& f) {
      const Vector2d mid = 0.5 * (f.a + f.b);  // the inside faces only
      return mid.x() > 0.0 && mid.x() < 4.0 && mid.y() > 0.0 && mid.y() < 3.0;
    });
    m.path = {exact_pose(truth.trajectory, 100.0), exact_pose(truth.trajectory, 102.0)};
    return m;
  }
};

double total_length(const std::vector<WallFace>& faces, bool reveals) {
  double sum = 0.0;
  for (const WallFace& f : faces) sum += f.reveal == reveals ? f.length() : 0.0;
  return sum;
}

// ---- walls.json ------------------------------------------------------------------------------

TEST(Map2dEvalWallsJson, ReadsTheSimulatorsWallsWithSegmentsAndOpenings) {
  const TrueWalls w = walls_of(R"(
name: small
materials: {plaster: 0.7}
walls:
  - points: [[0, 0], [6, 0], [6, 4]]
    height: 2.4
    thickness: 0.2
    material: plaster
    openings:
      - door: {along: 1.0, width: 1.0}
      - window: {along: 7.0, width: 1.5, sill: 0.9, head: 2.1}
  - points: [[0, 1], [0, 4]]
    base_z: 0.12
)");
  EXPECT_EQ(w.world, "small");
  ASSERT_EQ(w.walls.size(), 2u);
  const TrueWall& a = w.walls[0];
  EXPECT_EQ(a.id, 0u);
  EXPECT_EQ(a.material, "plaster");
  EXPECT_DOUBLE_EQ(a.thickness_m, 0.2);
  EXPECT_DOUBLE_EQ(a.height_m, 2.4);
  ASSERT_EQ(a.polyline.size(), 3u);
  // [0, 1], [2, 6] on the first leg; [6,0]-[6,1], [6,2.5]-[6,4] on the second.
  ASSERT_EQ(a.segments.size(), 4u);
  EXPECT_LT((a.segments[1].from - Vector2d(2, 0)).norm(), 1e-9);
  EXPECT_LT((a.segments[3].from - Vector2d(6, 2.5)).norm(), 1e-9);
  ASSERT_EQ(a.openings.size(), 2u);
  EXPECT_EQ(a.openings[0].kind, "door");
  EXPECT_EQ(a.openings[1].kind, "window");
  EXPECT_DOUBLE_EQ(a.openings[1].sill_m, 0.9);
  EXPECT_DOUBLE_EQ(a.openings[1].head_m, 2.1);
  EXPECT_LT((a.openings[1].to - Vector2d(6, 2.5)).norm(), 1e-9);
  EXPECT_EQ(w.walls[1].id, 1u);
  EXPECT_DOUBLE_EQ(w.walls[1].base_z_m, 0.12);
}

TEST(Map2dEvalWallsJson, RefusesWithTheFileThePathAndTheReason) {
  const auto error = [](const std::string& text) {
    auto w = parse_walls_json(text, "gt/walls.json");
    EXPECT_FALSE(w);
    if (w) return std::string();
    EXPECT_EQ(w.error().code, core::ErrorCode::kParse);
    return w.error().message;
  };
  EXPECT_EQ(
      error("{\"format\": \"yawscan-walls\", \"walls\": [").rfind("gt/walls.json: not JSON: ", 0),
      0u);
  EXPECT_EQ(error("[1, 2]"), "gt/walls.json: not a JSON object");
  EXPECT_EQ(error("{\"walls\": []}"), "gt/walls.json: lacks \"format\"");
  EXPECT_EQ(error("{\"format\": \"ply\", \"walls\": []}"),
            "gt/walls.json: format is \"ply\", not \"yawscan-walls\" (not a walls.json)");
  EXPECT_EQ(error("{\"format\": \"yawscan-walls\", \"version\": 2, \"walls\": []}"),
            "gt/walls.json: version 2.0 is not supported (1)");
  EXPECT_EQ(error("{\"format\": \"yawscan-walls\"}"), "gt/walls.json: lacks \"walls\"");
  const std::string wall =
      "{\"format\": \"yawscan-walls\", \"walls\": [{\"base_z_m\": 0, \"height_m\": 2, "
      "\"thickness_m\": 0.1, \"polyline\": [[0, 0], [1, 0]], ";
  EXPECT_EQ(error(wall + "\"segments\": [{\"from\": [0, 0], \"to\": [1, 0]}, {\"from\": [0], "
                         "\"to\": [1, 0]}]}]}"),
            "gt/walls.json: walls[0].segments[1].from: expected [x, y] (two numbers)");
  EXPECT_EQ(error(wall + "\"segments\": [], \"openings\": [{\"kind\": \"arch\"}]}]}"),
            "gt/walls.json: walls[0].openings[0].kind: \"arch\" is not door or window");
  EXPECT_EQ(error(wall + "\"segments\": {}}]}"),
            "gt/walls.json: walls[0].segments: expected an array");
  EXPECT_EQ(error("{\"format\": \"yawscan-walls\", \"walls\": [{\"height_m\": 2}]}"),
            "gt/walls.json: walls[0]: lacks \"base_z_m\"");
  EXPECT_EQ(error("{\"format\": \"yawscan-walls\", \"walls\": [{\"base_z_m\": 0, \"height_m\": "
                  "2, \"thickness_m\": \"thin\"}]}"),
            "gt/walls.json: walls[0].thickness_m: expected a number");
}

// ---- faces -----------------------------------------------------------------------------------

TEST(Map2dEvalFaces, AClosedRoomIsItsInsideAndOutsideOutlineWithSquareCorners) {
  const std::vector<WallFace> faces = wall_faces(walls_of(kRoom));
  ASSERT_EQ(faces.size(), 8u);
  EXPECT_NEAR(total_length(faces, false), kRoomInside + 2.0 * (4.1 + 3.1), 1e-9);
  EXPECT_NEAR(total_length(faces, true), 0.0, 1e-12);
  const auto one_of = [](double v, std::initializer_list<double> values) {
    return std::any_of(values.begin(), values.end(),
                       [v](double x) { return std::abs(v - x) < 1e-9; });
  };
  for (const WallFace& f : faces) {  // every end is a corner of the outline
    for (const Vector2d& p : {f.a, f.b}) {
      EXPECT_TRUE(one_of(p.x(), {-0.05, 0.05, 3.95, 4.05})) << p.transpose();
      EXPECT_TRUE(one_of(p.y(), {-0.05, 0.05, 2.95, 3.05})) << p.transpose();
    }
  }
}

TEST(Map2dEvalFaces, ADoorCutsBothFacesAndLeavesTwoReveals) {
  const std::vector<WallFace> faces = wall_faces(walls_of(R"(
name: door
walls:
  - points: [[0, 0], [5, 0]]
    thickness: 0.2
    openings:
      - door: {along: 2.0, width: 1.0}
)"));
  // Two faces each side of the door, a reveal at both wall ends and both door sides.
  EXPECT_NEAR(total_length(faces, false), 2.0 * 4.0, 1e-9);
  EXPECT_NEAR(total_length(faces, true), 4 * 0.2, 1e-9);
  EXPECT_EQ(faces.size(), 8u);
}

TEST(Map2dEvalFaces, AWindowIsAGapOnlyAtHeightsWithinIt) {
  const TrueWalls walls = walls_of(R"(
name: window
walls:
  - points: [[0, 0], [5, 0]]
    height: 2.5
    thickness: 0.1
    openings:
      - window: {along: 2.0, width: 1.0, sill: 0.9, head: 2.1}
)");
  EXPECT_NEAR(total_length(wall_faces(walls), false), 8.0, 1e-9);
  EXPECT_NEAR(total_length(wall_faces(walls, {1.5, false}), false), 8.0, 1e-9);
  EXPECT_NEAR(total_length(wall_faces(walls, {0.5, false}), false), 10.0, 1e-9);
  EXPECT_EQ(wall_faces(walls, {0.5, false}).size(), 4u);  // joined: one face each side
  EXPECT_NEAR(total_length(wall_faces(walls, {std::nullopt, true}), false), 10.0, 1e-9);
  EXPECT_TRUE(wall_faces(walls, {3.0, false}).empty());  // above the wall
}

TEST(Map2dEvalFaces, AWallEndingInsideAnotherIsCutAtItsFace) {
  const std::vector<WallFace> faces = wall_faces(walls_of(R"(
name: tee
walls:
  - points: [[0, 0], [4, 0]]
    thickness: 0.2
  - points: [[2, 0], [2, 3]]
    thickness: 0.1
)"));
  // The long wall's +y face is cut where the stem meets it; the stem starts at y = 0.1.
  double plus_y = 0.0, stem = 0.0;
  for (const WallFace& f : faces) {
    if (f.reveal) continue;
    if (f.normal.y() > 0.5) plus_y += f.length();
    if (f.wall == 1) stem += f.length();
  }
  EXPECT_NEAR(plus_y, 4.0 - 0.1, 1e-9);
  EXPECT_NEAR(stem, 2.0 * 2.9, 1e-9);
}

// ---- observability ---------------------------------------------------------------------------

// The observable length of the faces of `wall` whose normal points along `normal`.
double observable(const Map2dEvaluator& ev, std::size_t wall, const Vector2d& normal) {
  double sum = 0.0;
  for (std::size_t i = 0; i < ev.faces().size(); ++i) {
    const WallFace& f = ev.faces()[i];
    if (f.wall == wall && !f.reveal && f.normal.dot(normal) > 0.99) {
      sum += ev.observable_length_m(i);
    }
  }
  return sum;
}

const char* const kOcclusion = R"(
name: occlusion
walls:
  - {points: [[0, 2], [4, 2]], thickness: 0.1}      # 0: in front of the robot
  - {points: [[1, 4], [3, 4]], thickness: 0.1}      # 1: wholly behind wall 0
  - {points: [[6.5, 4], [8, 4]], thickness: 0.1}    # 2: beside its shadow
  - {points: [[2, -9], [4, -9]], thickness: 0.1}    # 3: 8.95 m and more away
  - {points: [[-4, 4], [0, 4]], thickness: 0.1}     # 4: partly in the shadow
)";

TEST(Map2dEvalObservable, WallsHideTheFacesBehindThemAndRangeLimitsTheRest) {
  Map2dTruth truth;
  truth.walls = walls_of(kOcclusion);
  truth.trajectory = trajectory_through({{2, 0, 0}, {2, 0, 0}});  // standing at (2, 0)
  const Map2dEvaluator ev(truth);
  EXPECT_EQ(ev.viewpoints(), 1u);
  const Vector2d down(0, -1), up(0, 1);
  EXPECT_NEAR(observable(ev, 0, down), 4.0, 1e-9);
  EXPECT_NEAR(observable(ev, 0, up), 0.0, 1e-12);  // its back
  EXPECT_NEAR(observable(ev, 1, down), 0.0, 1e-12);
  EXPECT_NEAR(observable(ev, 2, down), 1.5, 1e-9);
  EXPECT_NEAR(observable(ev, 3, up), 0.0, 1e-12);
  // The shadow's edge: the line over A's corner (0, 1.95) meets y = 3.95 at x = -2.0513.
  EXPECT_NEAR(observable(ev, 4, down), 4.0 - 2.0513, 0.05);
  EXPECT_NEAR(ev.observable_length_m(), 4.0 + 1.5 + 4.0 - 2.0513, 0.05);

  Map2dEvalConfig far;
  far.max_range_m = 10.0;
  const Map2dEvaluator ev_far(truth, far);
  EXPECT_NEAR(observable(ev_far, 3, up), 2.0, 1e-9);
  EXPECT_NEAR(observable(ev_far, 1, down), 0.0, 1e-12);
}

TEST(Map2dEvalObservable, OnlyTheSideFacingTheRobotIsObservable) {
  // A wall without thickness: its two faces coincide, so only the side test tells them apart.
  Map2dTruth truth;
  TrueWall w;
  w.height_m = 2.0;
  w.polyline = {{0, 2}, {4, 2}};
  w.segments = {{{0, 2}, {4, 2}}};
  truth.walls.walls = {w};
  truth.trajectory = trajectory_through({{2, 0, 0}, {2, 0, 0}});
  const Map2dEvaluator ev(truth);
  EXPECT_NEAR(observable(ev, 0, Vector2d(0, -1)), 4.0, 1e-9);
  EXPECT_NEAR(observable(ev, 0, Vector2d(0, 1)), 0.0, 1e-12);
}

TEST(Map2dEvalObservable, DrivingPastTheWallRevealsWhatWasBehindIt) {
  Map2dTruth truth;
  truth.walls = walls_of(kOcclusion);
  truth.trajectory = trajectory_through({{2, 0, 0}, {5.5, 3, 0}});  // to beyond wall 0's end
  const Map2dEvaluator ev(truth);
  EXPECT_GT(ev.viewpoints(), 15u);
  EXPECT_NEAR(observable(ev, 1, Vector2d(0, -1)), 2.0, 1e-9);
}

// The room with a cabinet taller than the band (2.2 m) before the north wall's middle, a 1 m
// sideboard before the south wall and a box hanging from 1.0 to 2.4 m before the east wall; the
// scanner 0.65 m above the base in the room's middle.
const char* const kFurnishedRoom = R"(
name: furnished
walls:
  - points: [[0, 0], [4, 0], [4, 3], [0, 3]]
    closed: true
    thickness: 0.1
    height: 2.5
boxes:
  - {at: [2.0, 2.7], size: [1.0, 0.3, 2.4]}
  - {at: [2.0, 0.3], size: [1.0, 0.4, 1.0]}
  - {at: [3.6, 1.5], size: [0.3, 1.0, 1.4], base_z: 1.0}
)";

struct FurnishedRoom {
  Map2dTruth truth;
  explicit FurnishedRoom(std::optional<double> scanner_height_m = 0.65,
                         const std::vector<Pose2>& path = {{2.0, 1.5, 0.0}, {2.0, 1.5, 0.0}}) {
    auto w = sim::world::load_world_text(kFurnishedRoom, "furnished.yaml");
    EXPECT_TRUE(w) << w.error().message;
    if (!w) return;
    auto walls = parse_walls_json(sim::world::walls_json(*w), "walls.json");
    EXPECT_TRUE(walls) << walls.error().message;
    auto mesh = parse_world_mesh_ply(sim::world::world_mesh_ply(*w), "world_mesh.ply");
    EXPECT_TRUE(mesh) << mesh.error().message;
    if (!walls || !mesh) return;
    truth.walls = *walls;
    truth.mesh = mesh->triangles;
    truth.trajectory = trajectory_through(path, 100.0, 2.0, scanner_height_m);
  }
};

TEST(Map2dEvalObservable, AWallHiddenAtEveryHeightOfTheBandIsNotObservableOneOverALowerOneIs) {
  const FurnishedRoom room;
  const Map2dEvaluator ev(room.truth);
  ASSERT_TRUE(ev.occlusion());
  const Vector2d north_inside(0, -1), south_inside(0, 1);
  // The cabinet's shadow on the north face (y 2.95) from (2, 1.5): its front (y 2.55) projected,
  // 1.0 * 1.45 / 1.05 = 1.38 m.
  const double north = observable(ev, 0, north_inside);
  EXPECT_NEAR(north, 3.9 - 1.381, 0.06);
  // Over the sideboard every line of sight to the south wall's band above ~1.2 m is free; under
  // the hanging box those to the east wall's band below ~1 m.
  EXPECT_NEAR(observable(ev, 0, south_inside), 3.9, 1e-9);
  EXPECT_NEAR(observable(ev, 0, Vector2d(-1, 0)), 2.9, 1e-9);

  // Driving to (0.5, 1.5) sees behind the cabinet's west part: hidden from every viewpoint is
  // only x 1.57 (past its back west corner from 0.5: 0.5 + 1.0 * 1.45 / 1.35) to 2.69 (past its
  // front east corner from 2).
  const FurnishedRoom driven(0.65, {{2.0, 1.5, 0.0}, {0.5, 1.5, 0.0}});
  const Map2dEvaluator ev_driven(driven.truth);
  EXPECT_GT(ev_driven.viewpoints(), 5u);
  EXPECT_NEAR(observable(ev_driven, 0, north_inside), 3.9 - (2.69 - 1.574), 0.06);

  // A map of every inside face: all of the band's observable wall covered; in plan, walls only,
  // the hidden part counts as missed.
  LineMap m = map_of(ev.faces(), Vector2d::Zero(), [](const WallFace& f) {
    const Vector2d mid = 0.5 * (f.a + f.b);
    return mid.x() > 0.0 && mid.x() < 4.0 && mid.y() > 0.0 && mid.y() < 3.0;
  });
  // ... but for the north face's hidden middle.
  m.features.erase(std::remove_if(m.features.begin(), m.features.end(),
                                  [](const MapFeature& f) { return f.frame.y > 2.9; }),
                   m.features.end());
  m.features.push_back(feature({0.05, 2.95}, {1.5, 2.95}));  // the cabinet's width missing: all
  m.features.push_back(feature({2.5, 2.95}, {3.95, 2.95}));  // of it in the cabinet's shadow
  m.path = {exact_pose(room.truth.trajectory, 100.0)};
  auto e = ev.evaluate(m);
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_TRUE(e->occlusion);
  EXPECT_NEAR(e->observable_walls_only_length_m, kRoomInside, 1e-6);
  EXPECT_NEAR(e->observable_length_m, kRoomInside - (3.9 - north), 1e-6);
  EXPECT_NEAR(e->coverage, 1.0, 1e-9);
  EXPECT_NEAR(e->coverage_walls_only, (kRoomInside - 1.0) / kRoomInside, 0.01);

  // Off, or without the scanner's positions: in plan, walls only, as without a mesh.
  Map2dEvalConfig off;
  off.occlusion = false;
  const FurnishedRoom unknown(std::nullopt);
  for (const Map2dEvaluator& plan :
       {Map2dEvaluator(room.truth, off), Map2dEvaluator(unknown.truth)}) {
    EXPECT_FALSE(plan.occlusion());
    EXPECT_NEAR(plan.observable_length_m(), kRoomInside, 1e-6);
    auto p = plan.evaluate(m);
    ASSERT_TRUE(p) << p.error().message;
    EXPECT_NEAR(p->coverage, p->coverage_walls_only, 1e-12);
    EXPECT_NEAR(p->coverage, (kRoomInside - 1.0) / kRoomInside, 0.01);
  }
}

// ---- map scores --------------------------------------------------------------------------------

TEST(Map2dEvalScores, APerfectMapCoversEverythingAndHasNothingSpurious) {
  const RoomCase room;
  const Map2dEvaluator ev(room.truth);
  EXPECT_NEAR(ev.observable_length_m(), kRoomInside, 1e-9);
  auto e = ev.evaluate(room.map());
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_EQ(e->features, 4u);
  EXPECT_NEAR(e->map_length_m, kRoomInside, 1e-9);
  EXPECT_NEAR(e->observable_length_m, kRoomInside, 1e-9);
  EXPECT_NEAR(e->coverage, 1.0, 1e-9);
  EXPECT_NEAR(e->spurious, 0.0, 1e-12);
  EXPECT_NEAR(e->spurious_length_m, 0.0, 1e-12);
  EXPECT_EQ(e->endpoints, 8u);
  EXPECT_EQ(e->endpoint_errors.count, 8u);
  EXPECT_NEAR(e->endpoint_errors.max_m, 0.0, 1e-6);
}

TEST(Map2dEvalScores, AMapTwoCentimetresOffStillCoversFiveCentimetresOffDoesNot) {
  const RoomCase room;
  const Map2dEvaluator ev(room.truth);
  auto near = ev.evaluate(room.map({0.02, 0.02}));
  ASSERT_TRUE(near) << near.error().message;
  EXPECT_GT(near->coverage, 0.98);  // only the ends beyond the shorter segments are lost
  auto off = ev.evaluate(room.map({0.05, 0.05}));
  ASSERT_TRUE(off) << off.error().message;
  EXPECT_NEAR(off->coverage, 0.0, 1e-12);
  EXPECT_NEAR(off->spurious, 0.0, 1e-12);  // inaccurate, not spurious
  EXPECT_NEAR(off->endpoint_errors.mean_m, std::hypot(0.05, 0.05), 1e-6);
}

TEST(Map2dEvalScores, ASegmentTurnedBeyondTheToleranceDoesNotCover) {
  const RoomCase room;
  const Map2dEvaluator ev(room.truth);
  LineMap m = room.map();
  for (MapFeature& f : m.features) f.frame.yaw += 3.0 * std::numbers::pi / 180.0;
  auto e = ev.evaluate(m);
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_NEAR(e->coverage, 0.0, 1e-12);
}

TEST(Map2dEvalScores, ASegmentInFreeSpaceIsSpuriousByItsLength) {
  const RoomCase room;
  const Map2dEvaluator ev(room.truth);
  LineMap m = room.map();
  m.features.push_back(feature({1.5, 1.0}, {2.5, 1.0}));
  auto e = ev.evaluate(m);
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_NEAR(e->spurious_length_m, 1.0, 1e-9);
  EXPECT_NEAR(e->spurious, 1.0 / (kRoomInside + 1.0), 1e-9);
  EXPECT_NEAR(e->coverage, 1.0, 1e-9);
  EXPECT_EQ(e->endpoint_errors.count, 8u);  // the new ends are far from any corner
}

TEST(Map2dEvalScores, TheSamplesAndThePictureShowWhereCoverageWasLostAndWhatIsSpurious) {
  const RoomCase room;
  const Map2dEvaluator ev(room.truth);
  LineMap m = room.map();
  m.features.erase(m.features.begin());                   // one wall unmapped
  m.features.push_back(feature({1.5, 1.0}, {2.5, 1.0}));  // a segment in free space
  auto e = ev.evaluate(m);
  ASSERT_TRUE(e) << e.error().message;
  double covered = 0.0, uncovered = 0.0;
  for (const Map2dEval::Sample& s : e->wall_samples) (s.ok ? covered : uncovered) += 0.05;
  EXPECT_NEAR(covered + uncovered, e->observable_length_m, 1e-6);  // 5 cm samples
  EXPECT_NEAR(covered, e->covered_length_m, 1e-6);
  EXPECT_GT(uncovered, 1.0);
  const auto spurious = std::count_if(e->map_samples.begin(), e->map_samples.end(),
                                      [](const Map2dEval::Sample& s) { return !s.ok; });
  EXPECT_EQ(spurious, 20);  // 1 m in 5 cm samples
  EXPECT_EQ(e->segments.size(), m.features.size());

  const std::string svg = map2d_eval_svg(ev, *e);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  const auto count = [&svg](const std::string& what) {
    std::size_t n = 0;
    for (auto at = svg.find(what); at != std::string::npos; at = svg.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<circle"), e->wall_samples.size() + static_cast<std::size_t>(spurious));
  EXPECT_EQ(count("<line"), ev.faces().size() + e->segments.size());
}

TEST(Map2dEvalScores, EndpointErrorsAreTheDistancesToTheNearestTrueCorner) {
  const RoomCase room;
  const Map2dEvaluator ev(room.truth);
  LineMap m = room.map();
  for (MapFeature& f : m.features) {  // 10 cm short at both ends
    f.s0 += 0.1;
    f.s1 -= 0.1;
  }
  auto e = ev.evaluate(m);
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_EQ(e->endpoint_errors.count, 8u);
  EXPECT_NEAR(e->endpoint_errors.mean_m, 0.1, 1e-6);
  EXPECT_NEAR(e->endpoint_errors.p95_m, 0.1, 1e-6);
  EXPECT_NEAR(e->coverage, (kRoomInside - 8 * 0.1) / kRoomInside, 1e-9);
  for (MapFeature& f : m.features) {  // now 40 cm short: no longer near a corner
    f.s0 += 0.3;
    f.s1 -= 0.3;
  }
  e = ev.evaluate(m);
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_EQ(e->endpoint_errors.count, 0u);
}

TEST(Map2dEvalScores, AMapAcrossAWindowIsNotSpuriousAcrossADoorIs) {
  Map2dTruth truth;
  truth.walls = walls_of(R"(
name: openings
walls:
  - points: [[0, 0], [8, 0]]
    thickness: 0.1
    openings:
      - window: {along: 2.0, width: 1.0, sill: 0.9, head: 2.1}
      - door: {along: 5.0, width: 1.0}
)");
  truth.trajectory = trajectory_through({{4, 2, 0}, {4.1, 2, 0}});
  const Map2dEvaluator ev(truth);
  LineMap m;
  m.features = {feature({0, 0.05}, {8, 0.05})};
  m.path = {exact_pose(truth.trajectory, 100.0)};
  auto e = ev.evaluate(m);
  ASSERT_TRUE(e) << e.error().message;
  // The door less the 10 cm margin either side (a segment overrunning a door's edge a little is
  // inaccurate, not spurious).
  EXPECT_NEAR(e->spurious_length_m, 0.8, 1e-9);
  EXPECT_NEAR(e->observable_length_m, 6.0, 1e-9);
  EXPECT_NEAR(e->coverage, 1.0, 1e-9);
}

// ---- the path ----------------------------------------------------------------------------------

// Driving 5 m while turning 1 rad, 100 .. 110 s; path poses every 2 s.
struct PathCase {
  Map2dTruth truth;
  PathCase() {
    truth.walls = walls_of(kRoom);
    truth.trajectory =
        trajectory_through({{0.5, 0.5, 0.0}, {3.0, 0.5, 0.5}, {3.0, 2.5, 1.0}}, 100.0, 5.0);
  }
  // estimate = truth ⊕ slam_error and odometry = truth ⊕ odometry_error but at the first pose.
  LineMap map(const Pose2& slam_error, const Pose2& odometry_error,
              const Eigen::Matrix3d& cov) const {
    LineMap m;
    for (int k = 0; k <= 5; ++k) {
      PathPose p = exact_pose(truth.trajectory, 100.0 + 2.0 * k);
      if (k > 0) {
        p.estimate = p.estimate * slam_error;
        p.odometry = p.odometry * odometry_error;
      }
      p.cov = cov;
      m.path.push_back(p);
    }
    return m;
  }
};

TEST(Map2dEvalPath, ErrorsOfTheEstimateAndOfOdometryAgainstTheTruth) {
  const PathCase c;
  const Map2dEvaluator ev(c.truth);
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.01, 0.0001, 0.01).asDiagonal();
  auto e = ev.evaluate(c.map({0.1, 0.0, 0.0}, {0.3, 0.0, 0.05}, cov));
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_EQ(e->path_poses, 6u);
  EXPECT_EQ(e->path_poses_scored, 6u);
  EXPECT_TRUE(e->anchored);
  EXPECT_EQ(e->slam.count, 6u);
  EXPECT_NEAR(e->slam.rms_m, std::sqrt(5 * 0.01 / 6.0), 1e-9);
  EXPECT_NEAR(e->slam.max_m, 0.1, 1e-9);
  EXPECT_NEAR(e->slam.yaw_rms_rad, 0.0, 1e-9);
  EXPECT_NEAR(e->slam.final_m, 0.1, 1e-9);
  EXPECT_NEAR(e->odometry.rms_m, std::sqrt(5 * 0.09 / 6.0), 1e-9);
  EXPECT_NEAR(e->odometry.yaw_rms_rad, std::sqrt(5 * 0.0025 / 6.0), 1e-9);
  EXPECT_NEAR(e->odometry.final_yaw_rad, -0.05, 1e-9);
  // The error lies along the robot's x, which P allows (0.1 m sigma): NEES 1. Taken in world
  // axes at the final yaw of 1 rad it would be about 70.
  ASSERT_TRUE(e->final_nees);
  EXPECT_NEAR(*e->final_nees, 1.0, 1e-9);
  EXPECT_TRUE(e->consistent);
  EXPECT_EQ(e->nees_poses, 6u);
  ASSERT_TRUE(e->nees_mean);
  EXPECT_NEAR(*e->nees_mean, 5.0 / 6.0, 1e-9);  // the first pose is exact
  EXPECT_NEAR(e->nees_within_bound, 1.0, 1e-12);
}

TEST(Map2dEvalPath, AnErrorTheCovarianceDoesNotAllowIsInconsistent) {
  const PathCase c;
  const Map2dEvaluator ev(c.truth);
  auto e = ev.evaluate(c.map({0.0, 0.1, 0.02}, {}, Eigen::Matrix3d::Identity() * 1e-4));
  ASSERT_TRUE(e) << e.error().message;
  ASSERT_TRUE(e->final_nees);
  EXPECT_NEAR(*e->final_nees, (0.01 + 0.0004) / 1e-4, 1e-6);
  EXPECT_FALSE(e->consistent);
  EXPECT_NEAR(e->nees_within_bound, 1.0 / 6.0, 1e-12);

  // A covariance that is not positive definite gives no NEES.
  e = ev.evaluate(c.map({0.0, 0.1, 0.0}, {}, Eigen::Matrix3d::Zero()));
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_FALSE(e->final_nees);
  EXPECT_FALSE(e->consistent);
  EXPECT_EQ(e->nees_poses, 0u);
  EXPECT_FALSE(e->nees_mean);
}

TEST(Map2dEvalPath, AnchoringMovesAMapInItsOwnFrameOntoTheWorld) {
  const RoomCase room;
  const Map2dEvaluator ev(room.truth);
  // The SLAM's frame: the world moved by G (the map = G⁻¹ · world).
  const Pose2 g{1.5, -1.0, 0.3};
  LineMap m = room.map();
  for (MapFeature& f : m.features) f.frame = g.inverse() * f.frame;
  for (PathPose& p : m.path) {
    p.estimate = g.inverse() * p.estimate;
    p.odometry = g.inverse() * p.odometry;
  }
  auto e = ev.evaluate(m);
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_NEAR(e->coverage, 1.0, 1e-9);
  EXPECT_NEAR(e->slam.max_m, 0.0, 1e-9);
  EXPECT_NEAR(e->anchor.x, g.x, 1e-9);
  EXPECT_NEAR(e->anchor.yaw, g.yaw, 1e-9);

  Map2dEvalConfig stored;
  stored.anchor = false;
  const Map2dEvaluator as_stored(room.truth, stored);
  e = as_stored.evaluate(m);
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_FALSE(e->anchored);
  EXPECT_LT(e->coverage, 0.05);
  EXPECT_GT(e->slam.max_m, 0.5);
}

TEST(Map2dEvalPath, PosesOutsideTheTrajectoryAreNotScored) {
  const PathCase c;
  const Map2dEvaluator ev(c.truth);
  LineMap m = c.map({}, {}, Eigen::Matrix3d::Identity() * 0.01);
  PathPose late = m.path.back();
  late.time = at_s(200.0);
  m.path.push_back(late);
  m.path.insert(m.path.begin(), late);
  auto e = ev.evaluate(m);
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_EQ(e->path_poses, 8u);
  EXPECT_EQ(e->path_poses_scored, 6u);
}

TEST(Map2dEvalPath, RefusesWithoutATrajectoryOrAPathToAnchorTo) {
  Map2dTruth no_trajectory;
  no_trajectory.walls = walls_of(kRoom);
  auto e = Map2dEvaluator(no_trajectory).evaluate({});
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("no trajectory"), std::string::npos) << e.error().message;

  const RoomCase room;
  const Map2dEvaluator ev(room.truth);
  LineMap m = room.map();
  m.path.clear();
  e = ev.evaluate(m);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, core::ErrorCode::kInvalidArgument);
  EXPECT_NE(e.error().message.find("the map has no path"), std::string::npos) << e.error().message;
  m = room.map();
  for (PathPose& p : m.path) p.time = at_s(1.0);
  e = ev.evaluate(m);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("no path pose lies within the trajectory (mono_s 100.000 .."),
            std::string::npos)
      << e.error().message;

  Map2dEvalConfig stored;
  stored.anchor = false;
  e = Map2dEvaluator(room.truth, stored).evaluate(m);
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_EQ(e->path_poses_scored, 0u);
  EXPECT_FALSE(e->final_nees);
  EXPECT_NEAR(e->coverage, 1.0, 1e-9);
}

// ---- the report ------------------------------------------------------------------------------

TEST(Map2dEvalReport, ListsTheFiguresByKeyWithNaWhereThereIsNothingToScore) {
  const RoomCase room;
  Map2dEvalConfig stored;
  stored.anchor = false;
  LineMap m = room.map();
  m.path.clear();
  auto e = Map2dEvaluator(room.truth, stored).evaluate(m);
  ASSERT_TRUE(e) << e.error().message;
  const std::vector<Map2dReportItem> report = map2d_report(*e);
  const auto find = [&](const std::string& key) -> const Map2dReportItem* {
    for (const Map2dReportItem& i : report) {
      if (i.key == key) return &i;
    }
    ADD_FAILURE() << "no " << key;
    return nullptr;
  };
  ASSERT_GE(report.size(), 3u);
  EXPECT_EQ(report[0].key, "world");
  EXPECT_EQ(std::get<std::string>(report[0].value), "room");
  EXPECT_EQ(report[1].key, "features");
  EXPECT_EQ(std::get<std::size_t>(report[1].value), 4u);
  const auto* coverage = find("coverage");
  ASSERT_NE(coverage, nullptr);
  ASSERT_TRUE(std::get<std::optional<double>>(coverage->value));
  EXPECT_NEAR(*std::get<std::optional<double>>(coverage->value), 1.0, 1e-9);
  for (const char* key : {"slam_rms_m", "odometry_yaw_rms_deg", "final_nees", "nees_mean"}) {
    const auto* item = find(key);
    ASSERT_NE(item, nullptr);
    EXPECT_FALSE(std::get<std::optional<double>>(item->value)) << key;
  }
  const auto* consistent = find("consistent");
  ASSERT_NE(consistent, nullptr);
  EXPECT_FALSE(std::get<bool>(consistent->value));
  const auto* bound = find("nees_bound_95");
  ASSERT_NE(bound, nullptr);
  EXPECT_NEAR(*std::get<std::optional<double>>(bound->value), 7.8147, 1e-12);
}

// ---- the folder --------------------------------------------------------------------------------

class Map2dEvalTruthDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("yawscan_map2d_eval_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) {
    ASSERT_TRUE(drivers::write_file_atomic((dir_ / name).string(), text));
  }
  fs::path dir_;
};

const char* const kTrajectoryCsv =
    "t_s,mono_s,base_x_m,base_y_m,base_z_m,base_roll_rad,base_pitch_rad,base_yaw_rad\n"
    "0,50.0,1,1,0,0,0,0\n"
    "1,51.0,2,1,0,0,0,0\n";

TEST_F(Map2dEvalTruthDir, ReadsWallsJsonAndTrajectoryCsv) {
  auto w = sim::world::load_world_text(kRoom, "room.yaml");
  ASSERT_TRUE(w) << w.error().message;
  write("walls.json", sim::world::walls_json(*w));
  write("trajectory.csv", kTrajectoryCsv);
  auto truth = load_map2d_truth(dir_.string());
  ASSERT_TRUE(truth) << truth.error().message;
  EXPECT_EQ(truth->walls.walls.size(), 1u);
  EXPECT_EQ(truth->trajectory.samples().size(), 2u);
  EXPECT_FALSE(truth->trajectory.samples()[0].scanner.allFinite());  // no x_m, y_m, z_m
  EXPECT_TRUE(truth->mesh.empty());                                  // no world_mesh.ply

  // The scanner's columns and the world's mesh, when there, for occlusion.
  write("trajectory.csv",
        "t_s,mono_s,x_m,y_m,z_m,base_x_m,base_y_m,base_z_m,base_roll_rad,base_pitch_rad,"
        "base_yaw_rad\n"
        "0,50.0,1.1,1,0.65,1,1,0,0,0,0\n");
  write("world_mesh.ply", sim::world::world_mesh_ply(*w));
  truth = load_map2d_truth(dir_.string());
  ASSERT_TRUE(truth) << truth.error().message;
  ASSERT_EQ(truth->trajectory.samples().size(), 1u);
  EXPECT_TRUE(truth->trajectory.samples()[0].scanner.isApprox(Eigen::Vector3d(1.1, 1, 0.65)));
  EXPECT_FALSE(truth->mesh.empty());
  write("world_mesh.ply", "ply\nformat binary_little_endian 1.0\nend_header\n");
  truth = load_map2d_truth(dir_.string());
  ASSERT_FALSE(truth);
  EXPECT_NE(truth.error().message.find("world_mesh.ply"), std::string::npos)
      << truth.error().message;
  truth = load_map2d_truth(dir_.string(), false);  // not read when occlusion is off
  ASSERT_TRUE(truth) << truth.error().message;
  EXPECT_TRUE(truth->mesh.empty());
  // Some of the scanner's columns but not all: the file is malformed.
  write("trajectory.csv",
        "t_s,mono_s,x_m,y_m,base_x_m,base_y_m,base_z_m,base_roll_rad,base_pitch_rad,"
        "base_yaw_rad\n"
        "0,50.0,1.1,1,1,1,0,0,0,0\n");
  truth = load_map2d_truth(dir_.string(), false);
  ASSERT_FALSE(truth);
  EXPECT_NE(truth.error().message.find("trajectory.csv:1"), std::string::npos)
      << truth.error().message;
}

TEST_F(Map2dEvalTruthDir, RefusesMissingOrMalformedFilesNamingThem) {
  auto truth = load_map2d_truth(dir_.string());
  ASSERT_FALSE(truth);
  EXPECT_EQ(truth.error().code, core::ErrorCode::kNotFound);
  EXPECT_NE(truth.error().message.find((dir_ / "walls.json").string()), std::string::npos)
      << truth.error().message;

  write("walls.json", "{\"format\": \"yawscan-walls\", \"walls\": []}");
  truth = load_map2d_truth(dir_.string());
  ASSERT_FALSE(truth);
  EXPECT_EQ(truth.error().code, core::ErrorCode::kNotFound);
  EXPECT_NE(truth.error().message.find((dir_ / "trajectory.csv").string()), std::string::npos)
      << truth.error().message;

  write("trajectory.csv", "t_s,mono_s,base_x_m\n0,1,2\n");
  truth = load_map2d_truth(dir_.string());
  ASSERT_FALSE(truth);
  EXPECT_EQ(truth.error().code, core::ErrorCode::kParse);
  EXPECT_EQ(truth.error().message.rfind((dir_ / "trajectory.csv").string() + ":1: ", 0), 0u)
      << truth.error().message;

  write("trajectory.csv", kTrajectoryCsv);
  write("walls.json", "{\"format\": \"yawscan-walls\", \"walls\": [1]}");
  truth = load_map2d_truth(dir_.string());
  ASSERT_FALSE(truth);
  EXPECT_EQ(truth.error().message,
            (dir_ / "walls.json").string() + ": walls[0]: expected an object");
}

}  // namespace
}  // namespace yawscan::eval
