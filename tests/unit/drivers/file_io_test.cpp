#include "yawscan/drivers/file_io.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

namespace yawscan::drivers {
namespace {

namespace fs = std::filesystem;

class FileIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("yawscan_file_io_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(FileIo, AtomicWriteCreatesAndReplaces) {
  const std::string path = (dir_ / "a.txt").string();
  ASSERT_TRUE(write_file_atomic(path, "one", 0600));
  EXPECT_EQ(*read_file(path), "one");
  ASSERT_TRUE(write_file_atomic(path, "two"));
  EXPECT_EQ(*read_file(path), "two");
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);  // the existing file's mode is kept
}

TEST_F(FileIo, AtomicWriteLeavesNoTemporaryFiles) {
  ASSERT_TRUE(write_file_atomic((dir_ / "b.txt").string(), std::string(100000, 'x')));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST_F(FileIo, AtomicWriteIntoMissingDirectoryFailsClearly) {
  auto r = write_file_atomic((dir_ / "no" / "c.txt").string(), "x");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::kNotFound);
  EXPECT_NE(r.error().message.find("no"), std::string::npos);
}

TEST_F(FileIo, ReadMissingFileIsNotFound) {
  auto r = read_file((dir_ / "missing").string());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::kNotFound);
}

}  // namespace
}  // namespace yawscan::drivers
