// The reconstruction loop as processes: yawscan-sim-reconstruct in the `box` world reconstructs
// the room by itself and stops, writes the model (PLY, 3DTK with poses), the maps (PNG, SVG), the
// run report and the ground truth; `yawscanctl eval reconstruct` scores it — the room's visible
// surface covered within 3 cm and from two directions, each scan registered within a centimetre;
// and, with --stream, a client watches every scan live.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "daemon_fixture.hpp"
#include "yawscan/drivers/stream/stream_client.hpp"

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
  // The path before each scan is what the robot drove (run.json's), not the sum of the plans: it
  // starts at 0, grows, and the last scan, after which the robot stood, has the whole run's.
  double before = 0.0;
  for (const auto& scan : j["per_scan"]) {
    EXPECT_GE(scan["path_before_m"].get<double>(), before);
    before = scan["path_before_m"].get<double>();
  }
  EXPECT_EQ(j["per_scan"].front()["path_before_m"].get<double>(), 0.0);
  EXPECT_NEAR(before, j["path_m"].get<double>(), 1e-9);
  EXPECT_GT(before, 1.0);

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

// A client watches the reconstruction live: with --stream the loop serves every scan as it makes
// it — each stop's registered scan and each made on the way — and the client, subscribed before
// the run began (--wait-clients), receives every one whole: a scan start, its points in blocks,
// a scan end announcing as many points as came, then the server closes. The stop scans are the
// model's clouds, point for point.
TEST(ReconstructCommand, StreamsEveryScanLiveToAClient) {
  namespace fs = std::filesystem;
  namespace ws = drivers::stream;
  const std::string out = ::testing::TempDir() + "reconstruct_box_stream";
  fs::remove_all(out);
  fs::create_directories(out);
  const std::string err = out + "/stderr.log";
  Process sim({kReconstruct, "--world", "box", "--out", out, "--no-hex-maps", "--stream",
               "127.0.0.1:0", "--wait-clients", "1", "--wait-timeout", "60"},
              {}, err);
  std::string address;
  ASSERT_TRUE(eventually(
      [&] {
        std::ifstream in(err);
        for (std::string line; std::getline(in, line);)
          if (line.rfind("stream: ", 0) == 0) address = line.substr(8);
        return !address.empty();
      },
      kPatience));
  auto endpoint = ws::parse_endpoint(address);
  ASSERT_TRUE(endpoint) << endpoint.error().message;
  ws::ClientOptions options;
  options.server = *endpoint;
  options.subscribe.frame = ws::Frame::kWorld;
  auto client = ws::StreamClient::connect(options);
  ASSERT_TRUE(client) << client.error().message;
  std::vector<std::uint32_t> announced, received;
  std::uint64_t gaps = 0, in_scan = 0;
  bool open = false;
  for (;;) {
    auto m = client->next(3 * std::chrono::milliseconds(kPatience));
    if (!m) break;  // the server closed the stream at the end of the run
    ASSERT_TRUE(*m) << "nothing for " << 3 * kPatience.count() << " s";
    const ws::Decoded& d = **m;
    if (d.type == ws::MsgType::kScanStart) {
      EXPECT_FALSE(open);
      open = true;
      in_scan = 0;
    } else if (d.type == ws::MsgType::kScanEnd) {
      EXPECT_TRUE(open);
      open = false;
      // Live: the first scan comes while the run goes on (its report is written at the end).
      if (announced.empty()) {
        EXPECT_FALSE(fs::exists(out + "/run.json"));
      }
      announced.push_back(std::get<ws::ScanMarker>(d.message).points);
      received.push_back(std::uint32_t(in_scan));
    } else if (const auto* p = std::get_if<ws::Points>(&d.message)) {
      in_scan += p->count();
    } else if (std::holds_alternative<ws::Gap>(d.message)) {
      ++gaps;
    }
  }
  ASSERT_EQ(sim.wait_exit(kPatience), 0);
  EXPECT_EQ(gaps, 0u);
  EXPECT_EQ(announced, received);
  std::ifstream run_file(out + "/run.json");
  const auto run = nlohmann::json::parse(run_file, nullptr, false);
  ASSERT_FALSE(run.is_discarded());
  const std::size_t stops = run["scans"].get<std::size_t>();
  EXPECT_EQ(announced.size(), stops + run["drive_scans"].get<std::size_t>());
  EXPECT_GE(stops, 3u);
  // The stop scans come each after the scans made on the way to it; the first one first. Its
  // points are the model's first cloud's.
  ASSERT_FALSE(announced.empty());
  std::ifstream ply(out + "/clouds/scan000.ply");
  std::size_t vertices = 0;
  for (std::string line; std::getline(ply, line) && line != "end_header";)
    if (line.rfind("element vertex ", 0) == 0) vertices = std::stoul(line.substr(15));
  EXPECT_GT(vertices, 10000u);
  EXPECT_EQ(announced.front(), vertices);
}

// `yawscanctl demo --mode reconstruct`, as users run it: the reconstruction with its live stream
// (the address printed), then its scores printed and the run's files left in the output folder.
TEST(ReconstructCommand, TheDemoReconstructsStreamsAndScores) {
  namespace fs = std::filesystem;
  const std::string out = ::testing::TempDir() + "reconstruct_demo";
  fs::remove_all(out);
  const CommandResult r = run_command(
      kCtl + " demo --mode reconstruct --world box --beta 1 --out " + out + " --stream-port 0");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("stream: 127.0.0.1:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("covered within 30 mm"), std::string::npos) << r.output;
  for (const char* f : {"run.json", "evaluation.txt", "clouds/scan000.ply", "maps/grid.png"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  std::ifstream run_file(out + "/run.json");
  const auto run = nlohmann::json::parse(run_file, nullptr, false);
  ASSERT_FALSE(run.is_discarded());
  EXPECT_EQ(run["beta"].get<double>(), 1.0);
  EXPECT_TRUE(run["stopped_by_itself"].get<bool>());
}

}  // namespace
}  // namespace yawscan::test
