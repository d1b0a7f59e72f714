// walls.json (walls as 2D segments with openings as gaps) and people.csv (t, person, x, y): their
// formats, and that they are written atomically into a folder that need not exist yet.
#include "yawscan/sim/world/ground_truth_files.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <sstream>

#include "yawscan/drivers/file_io.hpp"
#include "yawscan/sim/world/world_loader.hpp"

namespace yawscan::sim::world {
namespace {

using nlohmann::json;

World two_walls() {
  auto w = load_world_text(R"(
name: gt
materials: {plaster: 0.7}
walls:
  - points: [[0, 0], [10, 0]]
    height: 2.6
    thickness: 0.2
    base_z: 0.1
    material: plaster
    openings:
      - door: {along: 2.0, width: 1.0}
      - window: {along: 6.0, width: 1.5, sill: 0.9, head: 2.1}
  - points: [[0, 0], [0, 3], [2, 3]]
    openings:
      - door: {along: 3.5, width: 1.0}
)",
                           "gt.yaml");
  EXPECT_TRUE(w) << w.error().message;
  return *w;
}

TEST(WallsJson, ListsEveryWallWithItsHeightBaseAndMaterial) {
  const json doc = json::parse(walls_json(two_walls()));
  EXPECT_EQ(doc["format"], "yawscan-walls");
  EXPECT_EQ(doc["version"], 1);
  EXPECT_EQ(doc["world"], "gt");
  EXPECT_EQ(doc["units"], "m");
  ASSERT_EQ(doc["walls"].size(), 2u);
  const json& w0 = doc["walls"][0];
  EXPECT_EQ(w0["id"], 0);
  EXPECT_EQ(w0["material"], "plaster");
  EXPECT_DOUBLE_EQ(w0["base_z_m"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(w0["height_m"].get<double>(), 2.6);
  EXPECT_DOUBLE_EQ(w0["thickness_m"].get<double>(), 0.2);
  EXPECT_EQ(w0["polyline"], json::parse("[[0.0, 0.0], [10.0, 0.0]]"));
  EXPECT_EQ(doc["walls"][1]["material"], "default");
}

TEST(WallsJson, OpeningsAreGapsBetweenTheSegments) {
  const json doc = json::parse(walls_json(two_walls()));
  const json& w0 = doc["walls"][0];
  EXPECT_EQ(w0["segments"], json::parse(R"([
    {"from": [0.0, 0.0], "to": [2.0, 0.0]},
    {"from": [3.0, 0.0], "to": [6.0, 0.0]},
    {"from": [7.5, 0.0], "to": [10.0, 0.0]}])"));
  ASSERT_EQ(w0["openings"].size(), 2u);
  EXPECT_EQ(w0["openings"][0]["kind"], "door");
  EXPECT_EQ(w0["openings"][0]["from"], json::parse("[2.0, 0.0]"));
  EXPECT_EQ(w0["openings"][0]["to"], json::parse("[3.0, 0.0]"));
  EXPECT_DOUBLE_EQ(w0["openings"][0]["head_m"].get<double>(), 2.0);
  EXPECT_EQ(w0["openings"][1]["kind"], "window");
  EXPECT_DOUBLE_EQ(w0["openings"][1]["sill_m"].get<double>(), 0.9);
  EXPECT_DOUBLE_EQ(w0["openings"][1]["along_m"].get<double>(), 6.0);
  EXPECT_DOUBLE_EQ(w0["openings"][1]["width_m"].get<double>(), 1.5);
}

TEST(WallsJson, PolylineWallsSplitAtTheirCorners) {
  const json doc = json::parse(walls_json(two_walls()));
  const json& w1 = doc["walls"][1];
  EXPECT_EQ(w1["segments"], json::parse(R"([
    {"from": [0.0, 0.0], "to": [0.0, 3.0]},
    {"from": [0.0, 3.0], "to": [0.5, 3.0]},
    {"from": [1.5, 3.0], "to": [2.0, 3.0]}])"));
  ASSERT_EQ(w1["openings"].size(), 1u);
  EXPECT_EQ(w1["openings"][0]["from"], json::parse("[0.5, 3.0]"));
  EXPECT_EQ(w1["openings"][0]["to"], json::parse("[1.5, 3.0]"));
}

TEST(WallsJson, EmptyWorldHasNoWalls) {
  World w;
  w.name = "void";
  const json doc = json::parse(walls_json(w));
  EXPECT_TRUE(doc["walls"].empty());
}

TEST(WallsJson, NamesThatAreNotUtf8StillGiveValidJson) {
  World w = two_walls();
  w.name = "bad\xff\xfe";
  w.materials[1].name = "\xc3";
  const json doc = json::parse(walls_json(w));  // found by the fuzzer: this used to throw
  EXPECT_EQ(doc["world"], "bad\xef\xbf\xbd\xef\xbf\xbd");
  EXPECT_EQ(doc["walls"][0]["material"], "\xef\xbf\xbd");
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

World walkers() {
  World w;
  Person a;
  a.path = {{0, 0}, {10, 0}};
  a.speed_m_s = 1.0;
  Person b;
  b.path = {{0, 5}, {0, 9}};
  b.speed_m_s = 1.5;
  b.start_s = 1.0;
  b.loop = false;
  w.people = {a, b};
  return w;
}

TEST(PeopleCsv, OneRowPerPersonPerSampleWithAHeader) {
  const auto lines = lines_of(people_csv(walkers(), 2.0, 10.0));
  ASSERT_EQ(lines.size(), 1u + 21u * 2u);  // t = 0, 0.1, ..., 2.0
  EXPECT_EQ(lines[0], "t_s,person,x_m,y_m");
  EXPECT_EQ(lines[1], "0.000000,0,0.0000,0.0000");
  EXPECT_EQ(lines[2], "0.000000,1,0.0000,5.0000");
  EXPECT_EQ(lines[41], "2.000000,0,2.0000,0.0000");
  EXPECT_EQ(lines[42], "2.000000,1,0.0000,6.5000");
}

TEST(PeopleCsv, RowsAreWherePersonAtSaysAtThatTime) {
  const World w = walkers();
  const auto lines = lines_of(people_csv(w, 30.0, 4.0));
  for (std::size_t k = 1; k < lines.size(); ++k) {
    double t = 0, x = 0, y = 0;
    std::size_t id = 0;
    ASSERT_EQ(std::sscanf(lines[k].c_str(), "%lf,%zu,%lf,%lf", &t, &id, &x, &y), 4) << lines[k];
    const Eigen::Vector2d p = w.person_at(id, t);
    EXPECT_NEAR(x, p.x(), 1e-4) << lines[k];
    EXPECT_NEAR(y, p.y(), 1e-4) << lines[k];
  }
}

TEST(PeopleCsv, NothingToSampleGivesTheHeaderOnly) {
  EXPECT_EQ(people_csv(walkers(), 1.0, 0.0), "t_s,person,x_m,y_m\n");
  EXPECT_EQ(people_csv(walkers(), -1.0, 10.0), "t_s,person,x_m,y_m\n");
  EXPECT_EQ(lines_of(people_csv(World{}, 5.0, 10.0)).size(), 1u);
}

TEST(GroundTruthFile, IsWrittenIntoAFolderThatIsCreated) {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / ("yawscan_gt_" + std::to_string(::getpid()));
  const fs::path dir = root / "run" / "ground_truth";
  ASSERT_TRUE(write_ground_truth_file(dir.string(), "walls.json", "{}\n"));
  ASSERT_TRUE(write_ground_truth_file(dir.string(), "walls.json", "{\"walls\": []}\n"));
  auto text = drivers::read_file((dir / "walls.json").string());
  ASSERT_TRUE(text);
  EXPECT_EQ(*text, "{\"walls\": []}\n");
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1u);  // no temporary left behind
  fs::remove_all(root);
}

TEST(GroundTruthFile, UnwritableFolderIsAnError) {
  auto r = write_ground_truth_file("/proc/yawscan_no/such", "walls.json", "{}");
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message, ::testing::HasSubstr("/proc/yawscan_no/such"));
}

}  // namespace
}  // namespace yawscan::sim::world
