// Ground-truth readers: world_mesh.ply as the simulator writes it (and refusals naming file, line
// and reason), trajectory.csv's base pose interpolation and time mapping, people.csv positions.
#include "yawscan/eval/truth_files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "yawscan/drivers/file_io.hpp"
#include "yawscan/sim/world/ground_truth_files.hpp"
#include "yawscan/sim/world/mesh.hpp"
#include "yawscan/sim/world/world_loader.hpp"

namespace yawscan::eval {
namespace {

using Eigen::Vector3d;

sim::world::World small_world() {
  auto w = sim::world::load_world_text(R"(
name: small
materials: {plaster: 0.7, wood: 0.4}
walls:
  - points: [[0, 0], [6, 0], [6, 4]]
    height: 2.5
    thickness: 0.2
    material: plaster
    openings:
      - door: {along: 2.0, width: 1.0}
boxes:
  - {at: [3, 2], size: [1, 0.5, 0.8], yaw_deg: 15, material: wood}
cylinders:
  - pillar: {at: [1, 3], radius: 0.15, height: 2.0}
people:
  - path: [[1, 1], [5, 1]]
    speed_m_s: 1.0
    loop: false
)",
                                       "small.yaml");
  EXPECT_TRUE(w) << w.error().message;
  return *w;
}

TEST(WorldMeshPly, ReadsTheSimulatorsMeshFaceForFace) {
  const sim::world::World w = small_world();
  const auto expected = sim::world::tessellate_for_export(w, 24);
  auto mesh = parse_world_mesh_ply(sim::world::world_mesh_ply(w), "world_mesh.ply");
  ASSERT_TRUE(mesh) << mesh.error().message;
  ASSERT_EQ(mesh->triangles.size(), expected.size());
  ASSERT_EQ(mesh->material.size(), expected.size());
  ASSERT_EQ(mesh->object.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_LT((mesh->triangles[i].a - expected[i].a).norm(), 1e-6) << i;
    EXPECT_LT((mesh->triangles[i].b - expected[i].b).norm(), 1e-6) << i;
    EXPECT_LT((mesh->triangles[i].c - expected[i].c).norm(), 1e-6) << i;
    EXPECT_EQ(mesh->material[i], expected[i].material) << i;
    EXPECT_EQ(mesh->object[i], expected[i].object) << i;
  }
  ASSERT_EQ(mesh->material_names.size(), w.materials.size());
  for (std::size_t m = 0; m < w.materials.size(); ++m) {
    EXPECT_EQ(mesh->material_names[m], w.materials[m].name);
  }
}

TEST(WorldMeshPly, SplitsPolygonsIntoFansAndSkipsUnknownProperties) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment any tool\r\nelement vertex 4\r\nproperty float x\r\n"
      "property float y\r\nproperty float z\r\nproperty uchar red\r\nelement face 1\r\n"
      "property list uchar int vertex_indices\r\nproperty float quality\r\nend_header\r\n"
      "0 0 0 1\r\n1 0 0 2\r\n1 1 0 3\r\n0 1 0 4\r\n4 0 1 2 3 0.5\r\n\r\n";
  auto mesh = parse_world_mesh_ply(text, "quad.ply");
  ASSERT_TRUE(mesh) << mesh.error().message;
  ASSERT_EQ(mesh->triangles.size(), 2u);
  EXPECT_EQ(mesh->triangles[1].a, Vector3d(0, 0, 0));
  EXPECT_EQ(mesh->triangles[1].b, Vector3d(1, 1, 0));
  EXPECT_EQ(mesh->triangles[1].c, Vector3d(0, 1, 0));
  EXPECT_EQ(mesh->material, (std::vector<int>{0, 0}));
}

TEST(WorldMeshPly, AcceptsEmptyElements) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 0\nproperty double x\nproperty double y\n"
      "property double z\nelement face 0\nproperty list uchar int vertex_indices\n"
      "property int material\nproperty uint object\nend_header\n";
  auto mesh = parse_world_mesh_ply(text, "empty.ply");
  ASSERT_TRUE(mesh) << mesh.error().message;
  EXPECT_TRUE(mesh->triangles.empty());
}

const std::string kHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
    "property double z\nelement face 1\nproperty list uchar int vertex_indices\n"
    "property int material\nproperty uint object\nend_header\n";  // 11 lines

struct BadPly {
  std::string text;
  int line;
  std::string reason;
};

void PrintTo(const BadPly& bad, std::ostream* os) {
  *os << "line " << bad.line << ": " << bad.reason;
}

class WorldMeshPlyRefuses : public testing::TestWithParam<BadPly> {};

TEST_P(WorldMeshPlyRefuses, NamingFileLineAndReason) {
  const BadPly& bad = GetParam();
  auto mesh = parse_world_mesh_ply(bad.text, "gt/world_mesh.ply");
  ASSERT_FALSE(mesh);
  EXPECT_EQ(mesh.error().code, core::ErrorCode::kParse);
  const std::string prefix = "gt/world_mesh.ply:" + std::to_string(bad.line) + ": ";
  EXPECT_EQ(mesh.error().message.rfind(prefix, 0), 0u) << mesh.error().message;
  EXPECT_NE(mesh.error().message.find(bad.reason), std::string::npos) << mesh.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Garbage, WorldMeshPlyRefuses,
    testing::Values(
        BadPly{"solid stl\n", 1, "not a PLY file"},
        BadPly{"ply\nformat binary_little_endian 1.0\n", 2, "only 'format ascii 1.0'"},
        BadPly{"ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\n", 4, "no end_header"},
        BadPly{"ply\nformat ascii 1.0\nelement face 3\n", 3, "vertex, then face"},
        BadPly{"ply\nformat ascii 1.0\nelement vertex -3\n", 3, "not a non-negative integer"},
        BadPly{"ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nwhat is this\n", 5,
               "unexpected header line"},
        BadPly{kHeader + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3 0 0\n", 15, "vertex index '3'"},
        BadPly{kHeader + "0 0 0\n1 0 0\n0 one 0\n3 0 1 2 0 0\n", 14, "'one' is not a finite"},
        BadPly{kHeader + "0 0 0\n1 0 0\n0 1 nan\n3 0 1 2 0 0\n", 14, "'nan' is not a finite"},
        BadPly{kHeader + "0 0 0\n1 0 0 7\n0 1 0\n3 0 1 2 0 0\n", 13, "this line 4"},
        BadPly{kHeader + "0 0 0\n1 0 0\n", 14, "ends after 2 of 3 vertices"},
        BadPly{kHeader + "0 0 0\n1 0 0\n0 1 0\n", 15, "ends after 0 of 1 faces"},
        BadPly{kHeader + "0 0 0\n1 0 0\n0 1 0\n2 0 1 0 0\n", 15, "3 or more vertices"},
        BadPly{kHeader + "0 0 0\n1 0 0\n0 1 0\n5 0 1 2 0\n", 15, "lists 5 vertices"},
        BadPly{kHeader + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 0\n", 15, "incomplete"},
        BadPly{kHeader + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 0 0 9\n", 15, "too many"},
        BadPly{kHeader + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 0 -1\n", 15, "object '-1'"},
        BadPly{kHeader + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 0 0\n\n0 0 0\n", 17,
               "after the last face"}));

TEST(WorldMeshPly, HugeDeclaredCountsAreRefusedAtTheEndOfTheText) {
  // The declared count must not size any allocation: a 150-byte file claims 2^64 - 1 vertices.
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 18446744073709551615\nproperty double x\n"
      "property double y\nproperty double z\nelement face 18446744073709551615\n"
      "property list uchar int vertex_indices\nend_header\n1 2 3\n";
  auto mesh = parse_world_mesh_ply(text, "huge.ply");
  ASSERT_FALSE(mesh);
  EXPECT_NE(mesh.error().message.find("huge.ply:11: the file ends after 1 of 18446744073709551615"),
            std::string::npos)
      << mesh.error().message;
}

// Rows as yawscan-sim writes them (the LMS columns are not used).
std::string trajectory_row(double t_s, double mono_s, const Vector3d& xyz, const Vector3d& rpy) {
  char row[320];
  std::snprintf(row, sizeof row, "%.4f,%.6f,0,0,0,0,0,0,0,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", t_s,
                mono_s, xyz.x(), xyz.y(), xyz.z(), rpy.x(), rpy.y(), rpy.z());
  return row;
}
const std::string kTrajectoryHeader =
    "t_s,mono_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,drive_deg,base_x_m,base_y_m,base_z_m,"
    "base_roll_rad,base_pitch_rad,base_yaw_rad\n";

Eigen::Matrix3d rz_ry_rx(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch),
               cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d rx, ry, rz;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  return rz * ry * rx;
}

TEST(TrajectoryCsv, SampleRotationIsRzRyRxOfItsAngles) {
  const std::string text = kTrajectoryHeader +
                           trajectory_row(0.0, 500.0, {1, 2, 0.1}, {0.1, -0.2, 2.5}) +
                           trajectory_row(0.01, 500.01, {1, 2, 0.1}, {0.1, -0.2, 2.5});
  auto traj = parse_trajectory_csv(text, "trajectory.csv");
  ASSERT_TRUE(traj) << traj.error().message;
  ASSERT_EQ(traj->samples().size(), 2u);
  const auto p = traj->base_pose_at(core::mono_from_ns(500'000'000'000));
  ASSERT_TRUE(p);
  EXPECT_LT((p->rotation.toRotationMatrix() - rz_ry_rx(0.1, -0.2, 2.5)).norm(), 1e-12);
  EXPECT_LT((p->translation - Vector3d(1, 2, 0.1)).norm(), 1e-12);
}

TEST(TrajectoryCsv, InterpolatesTranslationLinearlyAndRotationBySlerp) {
  const std::string text = kTrajectoryHeader + trajectory_row(2.0, 100.0, {0, 0, 0}, {0, 0, 3.0}) +
                           trajectory_row(2.1, 100.1, {1, -2, 0.4}, {0, 0, -3.0});
  auto traj = parse_trajectory_csv(text, "trajectory.csv");
  ASSERT_TRUE(traj) << traj.error().message;
  // A quarter of the way: the short way round through +-pi (yaw 3.0 -> -3.0 is a 0.283 rad turn).
  const auto p = traj->base_pose_at(core::mono_from_ns(100'025'000'000));
  ASSERT_TRUE(p);
  EXPECT_LT((p->translation - Vector3d(0.25, -0.5, 0.1)).norm(), 1e-9);
  const double turn = 2 * M_PI - 6.0;
  EXPECT_LT((p->rotation.toRotationMatrix() - rz_ry_rx(0, 0, 3.0 + 0.25 * turn)).norm(), 1e-9);
}

TEST(TrajectoryCsv, HasNoPoseOutsideItsSamples) {
  const std::string text = kTrajectoryHeader + trajectory_row(0, 10.0, {0, 0, 0}, {0, 0, 0}) +
                           trajectory_row(1, 11.0, {1, 0, 0}, {0, 0, 0});
  auto traj = parse_trajectory_csv(text, "trajectory.csv");
  ASSERT_TRUE(traj);
  EXPECT_FALSE(traj->base_pose_at(core::mono_from_ns(9'999'999'999)));
  EXPECT_FALSE(traj->base_pose_at(core::mono_from_ns(11'000'000'001)));
  const auto end = traj->base_pose_at(core::mono_from_ns(11'000'000'000));
  ASSERT_TRUE(end);
  EXPECT_NEAR(end->translation.x(), 1.0, 1e-12);
}

TEST(TrajectoryCsv, MapsMonotonicTimeToSimulatedTime) {
  std::string text = kTrajectoryHeader;
  for (int k = 0; k < 50; ++k) {
    text += trajectory_row(0.01 * k, 12345.678901 + 0.01 * k, {0, 0, 0}, {0, 0, 0});
  }
  auto traj = parse_trajectory_csv(text, "trajectory.csv");
  ASSERT_TRUE(traj);
  const auto t = traj->sim_time_at(core::mono_from_ns(12'347'678'901'000));
  ASSERT_TRUE(t);
  EXPECT_NEAR(t->count(), 2.0, 1e-5);
  EXPECT_FALSE(Trajectory().sim_time_at(core::mono_from_ns(0)));
}

TEST(TrajectoryCsv, FindsColumnsByNameInAnyOrder) {
  const std::string text =
      "base_yaw_rad,base_pitch_rad,base_roll_rad,base_z_m,base_y_m,base_x_m,mono_s,t_s\n"
      "0.5,0,0,0,2,1,7.0,0\n";
  auto traj = parse_trajectory_csv(text, "t.csv");
  ASSERT_TRUE(traj) << traj.error().message;
  const auto p = traj->base_pose_at(core::mono_from_ns(7'000'000'000));
  ASSERT_TRUE(p);
  EXPECT_LT((p->translation - Vector3d(1, 2, 0)).norm(), 1e-12);
}

TEST(TrajectoryCsv, RefusesMissingColumnsShortRowsNumbersAndTimeGoingBack) {
  const auto error = [](const std::string& text) {
    auto traj = parse_trajectory_csv(text, "gt/trajectory.csv");
    return traj ? std::string("accepted") : traj.error().message;
  };
  EXPECT_EQ(error(""), "gt/trajectory.csv:1: expected the header line, found nothing");
  EXPECT_EQ(error("t_s,mono_s,base_x_m\n"),
            "gt/trajectory.csv:1: the header has no column 'base_y_m'");
  const std::string ok = kTrajectoryHeader + trajectory_row(0, 1, {0, 0, 0}, {0, 0, 0});
  EXPECT_EQ(error(ok + "1,2,3\n"), "gt/trajectory.csv:3: the header has 15 columns, this row 3");
  EXPECT_EQ(error(ok + trajectory_row(0.5, 0.5, {0, 0, 0}, {0, 0, 0})),
            "gt/trajectory.csv:3: mono_s '0.500000' is not after the previous row's");
  std::string bad = trajectory_row(0.5, 2, {0, 0, 0}, {0, 0, 0});
  bad.replace(bad.rfind(','), std::string::npos, ",x\n");
  EXPECT_EQ(error(ok + bad), "gt/trajectory.csv:3: base_yaw_rad 'x' is not a finite number");
}

TEST(PeopleCsv, InterpolatesLinearlyAndHoldsBeyondTheSamples) {
  auto people = parse_people_csv(
      "t_s,person,x_m,y_m\n0.0,0,1.0,2.0\n0.0,1,5,5\n0.1,0,2.0,2.0\n0.1,1,5,5\n0.2,0,2.0,4.0\n",
      "people.csv");
  ASSERT_TRUE(people) << people.error().message;
  ASSERT_EQ(people->size(), 2u);
  const auto at = [&](std::size_t k, double t) { return *people->position_at(k, SimTime(t)); };
  EXPECT_LT((at(0, 0.025) - Eigen::Vector2d(1.25, 2.0)).norm(), 1e-12);
  EXPECT_LT((at(0, 0.15) - Eigen::Vector2d(2.0, 3.0)).norm(), 1e-12);
  EXPECT_LT((at(0, -1.0) - Eigen::Vector2d(1.0, 2.0)).norm(), 1e-12);
  EXPECT_LT((at(0, 9.0) - Eigen::Vector2d(2.0, 4.0)).norm(), 1e-12);
  EXPECT_LT((at(1, 0.05) - Eigen::Vector2d(5, 5)).norm(), 1e-12);
  EXPECT_FALSE(people->position_at(2, SimTime(0.0)));
}

TEST(PeopleCsv, FollowsTheSimulatorsPeople) {
  const sim::world::World w = small_world();
  auto people = parse_people_csv(sim::world::people_csv(w, 3.0, 10.0), "people.csv");
  ASSERT_TRUE(people) << people.error().message;
  ASSERT_EQ(people->size(), 1u);
  for (double t : {0.0, 0.73, 1.5, 2.95}) {  // a straight path at constant speed: linear
    EXPECT_LT((*people->position_at(0, SimTime(t)) - w.person_at(0, t)).norm(), 1e-3) << t;
  }
}

TEST(PeopleCsv, RefusesBadPersonsAndTimeGoingBack) {
  const auto error = [](const std::string& text) {
    auto p = parse_people_csv(text, "people.csv");
    return p ? std::string("accepted") : p.error().message;
  };
  EXPECT_EQ(error("t_s,x_m,y_m\n"), "people.csv:1: the header has no column 'person'");
  EXPECT_EQ(error("t_s,person,x_m,y_m\n0,-1,0,0\n"),
            "people.csv:2: person '-1' is not a person index");
  EXPECT_EQ(error("t_s,person,x_m,y_m\n0,99999999999,0,0\n"),
            "people.csv:2: person '99999999999' is not a person index");
  EXPECT_EQ(error("t_s,person,x_m,y_m\n0.1,0,0,0\n0.1,0,1,1\n"),
            "people.csv:3: t_s '0.1' is not after this person's previous");
  EXPECT_EQ(error("t_s,person,x_m,y_m\n0.1,0,0,inf\n"),
            "people.csv:2: t_s, x_m and y_m must be finite numbers");
}

class GroundTruthDir : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("yawscan_eval_truth_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) {
    auto ok = sim::world::write_ground_truth_file(dir_.string(), name, text);
    ASSERT_TRUE(ok) << ok.error().message;
  }
  std::filesystem::path dir_;
};

TEST_F(GroundTruthDir, LoadsTheMeshAndTheOptionalFiles) {
  const sim::world::World w = small_world();
  write("world_mesh.ply", sim::world::world_mesh_ply(w));
  auto only_mesh = load_ground_truth(dir_.string());
  ASSERT_TRUE(only_mesh) << only_mesh.error().message;
  EXPECT_FALSE(only_mesh->mesh.triangles.empty());
  EXPECT_TRUE(only_mesh->trajectory.empty());
  EXPECT_TRUE(only_mesh->people.empty());

  write("people.csv", sim::world::people_csv(w, 1.0, 10.0));
  write("trajectory.csv", kTrajectoryHeader + trajectory_row(0, 3, {0, 0, 0}, {0, 0, 0}));
  auto all = load_ground_truth(dir_.string());
  ASSERT_TRUE(all) << all.error().message;
  EXPECT_EQ(all->people.size(), 1u);
  EXPECT_EQ(all->trajectory.samples().size(), 1u);
}

TEST_F(GroundTruthDir, NamesTheFileThatIsMissingOrMalformed) {
  auto missing = load_ground_truth(dir_.string());
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, core::ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find("world_mesh.ply"), std::string::npos);

  write("world_mesh.ply", sim::world::world_mesh_ply(small_world()));
  write("trajectory.csv", "t_s\n");
  auto bad = load_ground_truth(dir_.string());
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message.rfind((dir_ / "trajectory.csv").string() + ":1: ", 0), 0u)
      << bad.error().message;
}

}  // namespace
}  // namespace yawscan::eval
