// `yawscanctl register` as a process on the real 3DTK scans (../shared/data/3dtk_dat): scan001
// onto scan000 lands within a few centimetres and tenths of a degree of slam6D's published frame;
// the JSON has the documented fields; bad arguments and files are refused with the exit codes of
// docs/cli.md.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "daemon_fixture.hpp"

namespace yawscan::test {
namespace {

const std::string kData = std::string(YAWSCAN_SOURCE_DIR) + "/../shared/data/3dtk_dat/";

TEST(RegisterCommand, RegistersTheShipped3dtkScansLikeSlam6d) {
  if (!std::filesystem::exists(kData + "scan001.3d")) GTEST_SKIP() << "no " << kData;
  const CommandResult r = run_command(kCtl + " register " + kData + "scan000.3d " + kData +
                                      "scan001.3d --axis y --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.output;
  for (const char* key : {"transform", "pose", "rmse", "iterations", "time_ms", "converged"})
    EXPECT_TRUE(j.contains(key)) << key;
  ASSERT_EQ(j["transform"].size(), 4u);
  EXPECT_EQ(j["transform"][3], nlohmann::json::parse("[0.0, 0.0, 0.0, 1.0]"));
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_LT(j["rmse"].get<double>(), 0.1);
  // slam6D (scan001.frames, in our frame): t = (1.56796, 0.036331, -0.0908315) m, roll 0.251,
  // pitch 0.748, yaw 0.715 deg.
  const auto& p = j["pose"];
  EXPECT_NEAR(p[0][3].get<double>(), 1.56796, 0.03);
  EXPECT_NEAR(p[1][3].get<double>(), 0.036331, 0.03);
  EXPECT_NEAR(p[2][3].get<double>(), -0.0908315, 0.03);
  double xyz[3], rpy[3];
  ASSERT_EQ(std::sscanf(j["pose_text"].get<std::string>().c_str(), "%lf,%lf,%lf,%lf,%lf,%lf",
                        &xyz[0], &xyz[1], &xyz[2], &rpy[0], &rpy[1], &rpy[2]),
            6);
  EXPECT_NEAR(rpy[0], 0.251, 0.3);
  EXPECT_NEAR(rpy[1], 0.748, 0.3);
  EXPECT_NEAR(rpy[2], 0.715, 0.3);
}

TEST(RegisterCommand, RefusesBadArgumentsAndFiles) {
  const std::string dir = ::testing::TempDir() + "register_cli";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/a.csv") << "x,y,z\n0,0,0\n1,0,0\n";
  EXPECT_EQ(run_command(kCtl + " register " + dir + "/a.csv").code, 2);  // READING missing
  CommandResult r = run_command(kCtl + " register " + dir + "/a.csv " + dir + "/a.csv --guess 1,2");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--guess"), std::string::npos) << r.output;
  r = run_command(kCtl + " register " + dir + "/a.csv " + dir + "/a.csv --bounds 1,2,3");
  EXPECT_EQ(r.code, 2) << r.output;
  r = run_command(kCtl + " register " + dir + "/a.csv " + dir + "/missing.ply");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("missing.ply"), std::string::npos) << r.output;
  // Two points are nothing to register: a clear failure, not a made-up transform.
  r = run_command(kCtl + " register " + dir + "/a.csv " + dir + "/a.csv");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("did not converge"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace yawscan::test
