// The reconstruction loop as processes: yawscan-sim-reconstruct in the `box` world reconstructs
// the room by itself and stops, writes the model (PLY, 3DTK with poses), the maps (PNG, SVG), the
// run report and the ground truth; `yawscanctl eval reconstruct` scores it — the room's visible
// surface covered within 3 cm and from two directions, each scan registered within a centimetre.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "daemon_fixture.hpp"

namespace yawscan::test {
namespace {

const std::string kReconstruct = kTools + "/sim/yawscan-sim-reconstruct";

TEST(ReconstructCommand, ReconstructsTheBoxRoomByItselfAndScoresIt) {
  namespace fs = std::filesystem;
  const std::string out = ::testing::TempDir() + "reconstruct_box";
  fs::remove_all(out);
  const CommandResult run = run_command(kReconstruct + " --world box --out " + out);
  ASSERT_EQ(run.code, 0) << run.output;
  for (const char* f :
       {"run.json", "clouds/scan000.ply", "clouds/scan000.3d", "clouds/scan000.pose",
        "maps/grid.png", "maps/grid.svg", "maps/hex_map000.png", "ground_truth/world_mesh.ply",
        "ground_truth/scan_poses.csv"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  std::ifstream png(out + "/maps/grid.png", std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");

  const CommandResult r =
      run_command(kCtl + " eval reconstruct --json --truth " + out + "/ground_truth " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.output;
  EXPECT_TRUE(j["stopped_by_itself"].get<bool>());
  EXPECT_GE(j["scans"].get<int>(), 3);
  EXPECT_LE(j["scans"].get<int>(), 12);
  EXPECT_GE(j["covered"].get<double>(), 0.95) << r.output;
  EXPECT_GE(j["two_directions"].get<double>(), 0.8) << r.output;
  EXPECT_LE(j["max_error_m"].get<double>(), 0.01) << r.output;
  EXPECT_LE(j["max_yaw_error_deg"].get<double>(), 0.2) << r.output;
  EXPECT_GT(j["visible_area_m2"].get<double>(), 40.0);  // the room's floor, walls and ceiling
  EXPECT_LT(j["visible_area_m2"].get<double>(), j["surface_area_m2"].get<double>());
  double kinds_m2 = 0.0;
  for (const char* kind : {"floor", "ceiling", "walls_and_objects"}) {
    EXPECT_GT(j["by_kind"][kind]["visible_area_m2"].get<double>(), 5.0) << kind;
    EXPECT_GE(j["by_kind"][kind]["covered"].get<double>(), 0.9) << kind;
    kinds_m2 += j["by_kind"][kind]["visible_area_m2"].get<double>();
  }
  EXPECT_NEAR(kinds_m2, j["visible_area_m2"].get<double>(), 1e-6);
  ASSERT_EQ(j["per_scan"].size(), std::size_t(j["scans"].get<int>()));
  EXPECT_NEAR(j["per_scan"].back()["covered_after"].get<double>(), j["covered"].get<double>(),
              1e-9);

  // The holes as a cloud: the visible samples no point covers (fewer than 5 % of the ~10 cm
  // samples of a room > 40 m2; a 10 cm sample spans 0.01 m2).
  const std::string holes = out + "/holes.ply";
  ASSERT_EQ(run_command(kCtl + " eval reconstruct --truth " + out + "/ground_truth " + out +
                        " --uncovered " + holes)
                .code,
            0);
  std::ifstream hole_file(holes, std::ios::binary);
  std::string line;
  std::size_t hole_points = 0;
  while (std::getline(hole_file, line) && line != "end_header")
    std::sscanf(line.c_str(), "element vertex %zu", &hole_points);
  ASSERT_EQ(line, "end_header");
  EXPECT_NEAR(double(hole_points) * 0.01,
              (1.0 - j["covered"].get<double>()) * j["visible_area_m2"].get<double>(), 0.1);
  EXPECT_EQ(run_command(kCtl + " eval reconstruct --truth " + out + "/ground_truth " + out +
                        " --uncovered " + out + "/holes.csv")
                .code,
            2);

  // Refusals: a run folder without run.json, a missing truth.
  EXPECT_EQ(
      run_command(kCtl + " eval reconstruct --truth " + out + "/ground_truth " + out + "/maps")
          .code,
      1);
  EXPECT_EQ(run_command(kCtl + " eval reconstruct " + out).code, 2);
}

}  // namespace
}  // namespace yawscan::test
