// The cloud writer's copy of the latest finished scan for `save`: none before a scan finishes,
// then the newest one, written in the asked formats even when clouds.out_dir is empty, and a
// copy that outlives the pool's cloud being refilled.
#include "yawscan/daemon/cloud_writer.hpp"

#include <unistd.h>

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "yawscan/drivers/cloud_files.hpp"

namespace yawscan::daemon {
namespace {

namespace fs = std::filesystem;
using core::formats::CloudFormat;

class CloudWriterSave : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("yawscan_save_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A finished scan of `points` points, handed to the pool as the assembler does.
  static void finish_scan(CloudPool& pool, std::uint64_t index, std::size_t points) {
    core::Cloud* c = pool.acquire();
    ASSERT_NE(c, nullptr);
    c->index = index;
    for (std::size_t i = 0; i < points; ++i) {
      core::CloudPoint p;
      p.world = Eigen::Vector3f(static_cast<float>(i), 1.0f, 2.0f);
      p.range_m = 1.0f + static_cast<float>(i);
      p.beam = static_cast<std::uint16_t>(i);
      p.time = core::MonoTime{} + std::chrono::milliseconds(static_cast<long>(i));
      ASSERT_TRUE(c->push(p));
    }
    pool.finish(c);
  }

  fs::path dir_;
};

TEST_F(CloudWriterSave, RefusesUntilAScanHasFinished) {
  CloudPool pool(2, 1000, 16);
  CloudWriter writer(config::CloudsConfig{}, pool);
  auto r = writer.save_latest(dir_.string(), {CloudFormat::kPly});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::kNotFound);
  EXPECT_THAT(r.error().message, ::testing::HasSubstr("no 3D scan has finished"));
  EXPECT_FALSE(fs::exists(dir_));
}

TEST_F(CloudWriterSave, WritesTheNewestScanInTheAskedFormatsWithoutAnOutDir) {
  CloudPool pool(2, 1000, 16);
  config::CloudsConfig cc;  // out_dir empty: the writer itself writes nothing
  CloudWriter writer(cc, pool);
  finish_scan(pool, 4, 10);
  finish_scan(pool, 5, 20);
  writer.drain();            // both back in the pool (cleared, refilled later), the copy kept
  finish_scan(pool, 6, 30);  // finished but not yet taken by the writer: not the latest
  auto r = writer.save_latest(dir_.string(), {CloudFormat::kPly, CloudFormat::k3dtk});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->index, 5u);
  EXPECT_EQ(r->points, 20u);
  const std::string stem = (dir_ / "scan005").string();
  EXPECT_THAT(r->files, ::testing::ElementsAre(stem + ".ply", stem + ".3d", stem + ".pose"));
  for (const std::string& f : {stem + ".ply", stem + ".3d"}) {
    auto cloud = drivers::read_cloud(f);
    ASSERT_TRUE(cloud) << cloud.error().message;
    EXPECT_EQ(cloud->size(), 20u) << f;
  }
  EXPECT_EQ(writer.status()["written"], 0);  // out_dir empty: only the save wrote
}

TEST_F(CloudWriterSave, TheCopySurvivesThePoolReusingTheCloud) {
  CloudPool pool(2, 1000, 16);
  CloudWriter writer(config::CloudsConfig{}, pool);
  finish_scan(pool, 1, 7);
  writer.drain();
  // The pool's clouds are refilled and given back again, without the writer seeing them.
  for (int k = 0; k < 2; ++k) {
    core::Cloud* c = pool.acquire();
    ASSERT_NE(c, nullptr);
    c->index = 99;
    pool.discard(c);
  }
  auto r = writer.save_latest(dir_.string(), {CloudFormat::kPcd});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->index, 1u);
  auto cloud = drivers::read_cloud((dir_ / "scan001.pcd").string());
  ASSERT_TRUE(cloud) << cloud.error().message;
  ASSERT_EQ(cloud->size(), 7u);
  EXPECT_FLOAT_EQ(cloud->x[6], 6.0f);
}

}  // namespace
}  // namespace yawscan::daemon
