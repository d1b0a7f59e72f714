// Cloud files through real temporary files: every format written atomically and read back by
// its extension, errors naming the file, and the 3DTK example scan from ../shared/data/.
#include "yawscan/drivers/cloud_files.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include <gtest/gtest.h>

#include "yawscan/drivers/file_io.hpp"

namespace yawscan::drivers {
namespace {

namespace fs = std::filesystem;
using core::formats::CloudFormat;

core::Cloud small_cloud() {
  core::Cloud c;
  c.index = 7;
  c.origin.time = core::mono_from_ns(42000000123);
  c.origin.translation = {1.0, -2.0, 0.5};
  c.origin.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  for (int i = 0; i < 10; ++i) {
    core::CloudPoint p;
    p.world = {static_cast<float>(i), 2.0f - static_cast<float>(i) * 0.5f, 0.25f};
    p.intensity = static_cast<float>(i) / 10.0f;
    p.time = core::mono_from_ns(42000000123 + i * 1000);
    p.line = static_cast<std::uint32_t>(i / 3);
    p.beam = static_cast<std::uint16_t>(i % 3);
    c.push(p);
  }
  core::StampedPose s = c.origin;
  c.push_track(s);
  return c;
}

class CloudFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("yawscan_cloud_files_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

TEST_F(CloudFiles, EveryFormatWritesItsFilesAndReadsBackByExtension) {
  const core::Cloud c = small_cloud();
  for (auto format : core::formats::kCloudFormats) {
    const std::string stem = "scan007_" + std::string(core::formats::to_string(format));
    auto paths = write_cloud(c, format, dir_.string(), stem);
    ASSERT_TRUE(paths) << paths.error().message;
    const bool tdtk = format == CloudFormat::k3dtk || format == CloudFormat::k3dtkReflectance;
    ASSERT_EQ(paths->size(), tdtk ? 2u : 1u);
    auto back = read_cloud(paths->front());
    ASSERT_TRUE(back) << back.error().message;
    ASSERT_EQ(back->size(), c.size()) << stem;
    EXPECT_NEAR(back->x[9], c.x[9], 1e-5) << stem;
    EXPECT_NEAR(back->y[9], c.y[9], 1e-5) << stem;
    EXPECT_TRUE(back->origin.isometry().isApprox(c.origin.isometry(), 1e-12)) << stem;
    if (!tdtk) {
      EXPECT_EQ(back->time_ns, c.time_ns) << stem;
      EXPECT_EQ(back->origin.time, c.origin.time) << stem;
      EXPECT_EQ(back->index, 7u);
    }
    if (format == CloudFormat::kPly) {
      EXPECT_EQ(back->track.size(), 1u);
    }
  }
}

TEST_F(CloudFiles, ThreeDtkWritesScanAndPoseUnderTheStemAndReadsTheScanNumber) {
  auto paths = write_cloud(small_cloud(), CloudFormat::k3dtkReflectance, dir_.string(), "scan012");
  ASSERT_TRUE(paths) << paths.error().message;
  EXPECT_EQ(entries(), (std::vector<std::string>{"scan012.3d", "scan012.pose"}));
  EXPECT_EQ((*paths)[0], (dir_ / "scan012.3d").string());
  EXPECT_EQ((*paths)[1], (dir_ / "scan012.pose").string());
  auto back = read_cloud((*paths)[0]);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->index, 12u);
  EXPECT_FLOAT_EQ(back->intensity[3], 0.3f);
}

TEST_F(CloudFiles, AtomicWritesLeaveNoTemporaryFilesAndReplaceOldOnes) {
  core::Cloud c = small_cloud();
  ASSERT_TRUE(write_cloud(c, CloudFormat::kPly, dir_.string(), "a"));
  c.push(core::CloudPoint{});
  ASSERT_TRUE(write_cloud(c, CloudFormat::kPly, dir_.string(), "a"));
  ASSERT_TRUE(write_cloud(c, CloudFormat::kPcd, dir_.string(), "a"));
  EXPECT_EQ(entries(), (std::vector<std::string>{"a.pcd", "a.ply"}));
  auto back = read_cloud((dir_ / "a.ply").string());
  ASSERT_TRUE(back);
  EXPECT_EQ(back->size(), 11u);
}

TEST_F(CloudFiles, ErrorsNameTheFile) {
  const std::string bad = (dir_ / "bad.PLY").string();
  ASSERT_TRUE(write_file_atomic(bad, "ply\nformat ascii 1.0\nelement vertex 2\n"));
  auto r = read_cloud(bad);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::kParse);
  EXPECT_EQ(r.error().message.rfind(bad + ": PLY header", 0), 0u) << r.error().message;

  auto missing = read_cloud((dir_ / "none.pcd").string());
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, core::ErrorCode::kNotFound);

  ASSERT_TRUE(write_file_atomic((dir_ / "scan001.3d").string(), "1 2 3\n"));
  auto no_pose = read_cloud((dir_ / "scan001.3d").string());
  ASSERT_FALSE(no_pose);
  EXPECT_EQ(no_pose.error().code, core::ErrorCode::kNotFound);
  EXPECT_NE(no_pose.error().message.find("scan001.pose"), std::string::npos);

  auto ext = read_cloud((dir_ / "cloud.las").string());
  ASSERT_FALSE(ext);
  EXPECT_EQ(ext.error().code, core::ErrorCode::kInvalidArgument);

  auto stem = write_cloud(small_cloud(), CloudFormat::kPly, dir_.string(), "");
  ASSERT_FALSE(stem);
  EXPECT_EQ(stem.error().code, core::ErrorCode::kInvalidArgument);
  auto no_dir = write_cloud(small_cloud(), CloudFormat::kPly, (dir_ / "no").string(), "x");
  ASSERT_FALSE(no_dir);
  EXPECT_EQ(no_dir.error().code, core::ErrorCode::kNotFound);
}

TEST(CloudFilesShared, ReadsTheThreeDtkExampleScan) {
  const std::string path =
      (fs::path(YAWSCAN_SOURCE_DIR) / ".." / "shared" / "data" / "3dtk_dat" / "scan000.3d")
          .string();
  if (!fs::exists(path)) GTEST_SKIP() << "no " << path << " (shared data absent)";
  auto c = read_cloud(path);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->size(), 81360u);
  EXPECT_EQ(c->index, 0u);
  EXPECT_EQ(c->origin.translation, Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace yawscan::drivers
