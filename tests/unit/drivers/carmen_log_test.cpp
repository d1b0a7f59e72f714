// CARMEN logs: the three shipped corrected logs read in place (../shared/data/carmen/), FLASER /
// ROBOTLASER1 / ODOM lines, CARMEN's beam angles, bad lines skipped and counted with the first
// error kept, gzip told by its magic, truncated gzip refused, and laser records as Scan2s.
#include "yawscan/drivers/map2d/carmen_log.hpp"

#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include <gtest/gtest.h>

#include "yawscan/drivers/file_io.hpp"

namespace yawscan::drivers::map2d {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

const fs::path kCarmenDir = fs::path(YAWSCAN_SOURCE_DIR) / ".." / "shared" / "data" / "carmen";

// Gzip `text` the way gzip(1) would, with zlib's file API.
std::string gzip_bytes(const std::string& text, const fs::path& scratch) {
  gzFile g = gzopen(scratch.c_str(), "wb");
  EXPECT_NE(g, nullptr);
  if (g == nullptr) return {};
  EXPECT_EQ(gzwrite(g, text.data(), static_cast<unsigned>(text.size())),
            static_cast<int>(text.size()));
  gzclose(g);
  auto bytes = read_file(scratch.string());
  EXPECT_TRUE(bytes);
  fs::remove(scratch);
  return bytes ? *bytes : std::string();
}

std::string flaser(int n, double range, double x, double y, double yaw, double t) {
  std::string s = "FLASER " + std::to_string(n);
  for (int i = 0; i < n; ++i) s += " " + std::to_string(range);
  for (double v : {x, y, yaw, x, y, yaw}) s += " " + std::to_string(v);
  return s + " " + std::to_string(t) + " host " + std::to_string(t) + "\n";
}

struct Shipped {
  const char* file;
  std::size_t lasers, beams, odometry, unknown, lines;
  double angle_step;
  float first_range, last_range;
  core::map2d::Pose2 first_pose;
  double first_time_s;
  std::size_t first_line, first_hits;
};

// Counted with zcat | awk on the files (docs/formats.md): NEFF lines are the unknown messages.
const Shipped kShipped[] = {
    {"intel-corrected.log.gz",
     910,
     180,
     14541,
     910,
     16365,
     kPi / 180.0,
     1.09f,
     1.23f,
     {0.600266, -0.0320327, -0.354665},
     32.9068,
     175,
     165},
    {"freiburg-079-corrected.log.gz",
     4791,
     360,
     9725,
     4791,
     19496,
     kPi / 360.0,
     1.65f,
     1.0f,
     {0.00123601, -0.00106807, 2.85e-05},
     0.227623,
     192,
     359},
    {"csail-corrected.log.gz",
     406,
     361,
     2394,
     406,
     3327,
     kPi / 360.0,
     81.91f,
     2.12f,
     {0.154, 0.068, 0.562729},
     1.13486e+09,
     184,
     322},
};

TEST(CarmenLog, ReadsTheShippedLogsWithEveryRecordAndNoSkippedLine) {
  for (const Shipped& s : kShipped) {
    const fs::path path = kCarmenDir / s.file;
    if (!fs::exists(path)) GTEST_SKIP() << "no " << path << " (shared data absent)";
    SCOPED_TRACE(s.file);
    const auto log = read_carmen_log(path.string());
    ASSERT_TRUE(log) << log.error().message;
    EXPECT_EQ(log->lasers.size(), s.lasers);
    EXPECT_EQ(log->odometry.size(), s.odometry);
    EXPECT_EQ(log->unknown_messages, s.unknown);
    EXPECT_EQ(log->lines, s.lines);
    EXPECT_EQ(log->comments, 2u);
    EXPECT_EQ(log->skipped_lines, 0u) << log->first_error;
    EXPECT_TRUE(log->first_error.empty());
    EXPECT_EQ(log->comments + log->params + log->unknown_messages + log->lasers.size() +
                  log->odometry.size(),
              log->lines);
    ASSERT_FALSE(log->lasers.empty());
    for (const CarmenLaser& l : log->lasers) {
      ASSERT_EQ(l.ranges.size(), s.beams);
      ASSERT_EQ(l.type, CarmenLaserType::kFlaser);
    }
    const CarmenLaser& first = log->lasers.front();
    EXPECT_EQ(first.line, s.first_line);
    EXPECT_FLOAT_EQ(first.ranges.front(), s.first_range);
    EXPECT_FLOAT_EQ(first.ranges.back(), s.last_range);
    EXPECT_DOUBLE_EQ(first.start_angle_rad, -kPi / 2.0);
    EXPECT_DOUBLE_EQ(first.angle_step_rad, s.angle_step);
    EXPECT_DOUBLE_EQ(first.laser_pose.x, s.first_pose.x);
    EXPECT_DOUBLE_EQ(first.laser_pose.y, s.first_pose.y);
    EXPECT_DOUBLE_EQ(first.laser_pose.yaw, s.first_pose.yaw);
    EXPECT_DOUBLE_EQ(first.odom_pose.yaw, s.first_pose.yaw);
    EXPECT_DOUBLE_EQ(first.time_s, s.first_time_s);
    EXPECT_EQ(to_scan2(first).points.size(), s.first_hits);
  }
}

TEST(CarmenLog, FlaserBeamsFollowCarmensAngleIncrement) {
  // 180 beams: -90..+89 deg (the SICK's 181st dropped); 361: -90..+90; 360: -90..+89.5.
  const std::pair<int, double> cases[] = {{180, 89.0}, {181, 90.0}, {360, 89.5},
                                          {361, 90.0}, {401, 10.0}, {4, 90.0}};
  for (const auto& [n, last_deg] : cases) {
    const auto log = parse_carmen_log(flaser(n, 2.0, 0, 0, 0, 1.0), "t.log");
    ASSERT_TRUE(log);
    ASSERT_EQ(log->lasers.size(), 1u) << log->first_error;
    const CarmenLaser& l = log->lasers[0];
    const double last = l.start_angle_rad + (n - 1) * l.angle_step_rad;
    EXPECT_NEAR(last, last_deg * kDeg, 1e-12) << n << " beams";
  }
}

TEST(CarmenLog, ParsesRobotLaser1AndOdomFields) {
  const std::string text =
      "# comment\n"
      "PARAM robot_length 0.5 1.0 host 1.0\n"
      "ROBOTLASER1 0 -1.5 3.0 0.5 30.0 0.01 0 5 1 2 3 4 30 2 7 8 "
      "1.5 2.5 0.25 1.0 2.0 0.2 0.3 0.1 0.5 0.4 0 12.25 host 12.5\r\n"
      "ODOM 1.5 -2 0.75 0.3 -0.1 0.05 13.5 host 13.6\n"
      "ODOM 1 2 3 0 0 0 14\n";  // older logs: no host and logger time
  const auto log = parse_carmen_log(text, "t.log");
  ASSERT_TRUE(log);
  EXPECT_EQ(log->skipped_lines, 0u) << log->first_error;
  EXPECT_EQ(log->lines, 5u);
  EXPECT_EQ(log->params, 1u);
  ASSERT_EQ(log->lasers.size(), 1u);
  const CarmenLaser& l = log->lasers[0];
  EXPECT_EQ(l.type, CarmenLaserType::kRobotLaser1);
  EXPECT_EQ(l.line, 3u);
  EXPECT_EQ(l.ranges, (std::vector<float>{1, 2, 3, 4, 30}));
  EXPECT_DOUBLE_EQ(l.start_angle_rad, -1.5);
  EXPECT_DOUBLE_EQ(l.angle_step_rad, 0.5);
  EXPECT_DOUBLE_EQ(l.max_range_m, 30.0);
  EXPECT_DOUBLE_EQ(l.laser_pose.x, 1.5);
  EXPECT_DOUBLE_EQ(l.laser_pose.yaw, 0.25);
  EXPECT_DOUBLE_EQ(l.odom_pose.x, 1.0);
  EXPECT_DOUBLE_EQ(l.odom_pose.yaw, 0.2);
  EXPECT_DOUBLE_EQ(l.time_s, 12.25);
  ASSERT_EQ(log->odometry.size(), 2u);
  const CarmenOdom& o = log->odometry[0];
  EXPECT_DOUBLE_EQ(o.pose.x, 1.5);
  EXPECT_DOUBLE_EQ(o.pose.y, -2.0);
  EXPECT_DOUBLE_EQ(o.pose.yaw, 0.75);
  EXPECT_DOUBLE_EQ(o.tv_m_s, 0.3);
  EXPECT_DOUBLE_EQ(o.rv_rad_s, -0.1);
  EXPECT_DOUBLE_EQ(o.accel_m_s2, 0.05);
  EXPECT_DOUBLE_EQ(o.time_s, 13.5);
  EXPECT_DOUBLE_EQ(log->odometry[1].time_s, 14.0);
}

TEST(CarmenLog, BadLinesAreSkippedAndCountedAndTheNextLinesStillRead) {
  std::string text = flaser(3, 1.0, 0, 0, 0, 1.0);
  text += "FLASER 3 1.0 abc 2.0 0 0 0 0 0 0 2.0 host 2.0\n";  // a bad number
  text += "FLASER 5 1.0 2.0 3.0 0 0 0 0 0 0 3.0 host 3.0\n";  // fewer fields than the count
  text += "FLASER 3 1 2 3 0 0 0 0 0 0 4.0 host 4.0 extra\n";  // more
  text += "ODOM 1 2 nan 0 0 0 5.0 host 5.0\n";                // not finite
  text += "ODOM 1 2\n";                                       // cut short
  text += "\x01\x02garbage\n";                                // not a message
  text += "NEFF 27.6 0 pippo 0\nSYNC x\n";                    // other messages: counted
  text += flaser(3, 2.0, 1, 1, 0, 6.0);
  const auto log = parse_carmen_log(text, "bad.log");
  ASSERT_TRUE(log);
  EXPECT_EQ(log->lines, 10u);
  EXPECT_EQ(log->skipped_lines, 6u);
  EXPECT_EQ(log->unknown_messages, 2u);
  ASSERT_EQ(log->lasers.size(), 2u);
  EXPECT_EQ(log->lasers[1].line, 10u);
  EXPECT_DOUBLE_EQ(log->lasers[1].time_s, 6.0);
  EXPECT_TRUE(log->odometry.empty());
  EXPECT_EQ(log->first_error, "bad.log:2: FLASER: a range 'abc' is not a finite number");

  const auto count = parse_carmen_log("FLASER 20 1.0 2.0 3.0 0 0 0 0 0 0 3.0 host 3.0\n", "c.log");
  ASSERT_TRUE(count);
  EXPECT_EQ(count->first_error, "c.log:1: FLASER: the beam count 20 but only 12 fields follow");
  const auto extra = parse_carmen_log("FLASER 1 1 0 0 0 0 0 0 4 host 4 extra\n", "e.log");
  ASSERT_TRUE(extra);
  EXPECT_EQ(extra->skipped_lines, 1u);
  EXPECT_NE(extra->first_error.find("e.log:1: FLASER: "), std::string::npos) << extra->first_error;
}

TEST(CarmenLog, EmptyTextAndATextWithoutTrailingNewlineParse) {
  const auto empty = parse_carmen_log("", "e.log");
  ASSERT_TRUE(empty);
  EXPECT_EQ(empty->lines, 0u);
  std::string text = flaser(2, 1.0, 0, 0, 0, 1.0);
  text.pop_back();
  const auto log = parse_carmen_log(text, "t.log");
  ASSERT_TRUE(log);
  EXPECT_EQ(log->lasers.size(), 1u);
  EXPECT_EQ(log->skipped_lines, 0u) << log->first_error;
}

TEST(CarmenScan, KeepsReturnsInTheRangeWindowWithBeamCovariances) {
  CarmenLaser l;
  l.time_s = 2.5;
  l.ranges = {1.0f, 81.83f, 81.91f, 0.05f, 2.0f, 60.0f};
  l.start_angle_rad = -kPi / 2.0;
  l.angle_step_rad = kPi / 180.0;
  l.laser_pose = {1.0, 2.0, 0.5};
  l.odom_pose = {9.0, 9.0, 0.0};
  const CarmenScanConfig config;
  const core::map2d::Scan2 s = to_scan2(l, config, 42);
  EXPECT_EQ(s.index, 42u);
  EXPECT_EQ(core::to_ns(s.time), 2500000000);
  EXPECT_DOUBLE_EQ(s.odometry.x, 1.0);
  EXPECT_DOUBLE_EQ(s.odometry.yaw, 0.5);
  ASSERT_EQ(s.points.size(), 2u);  // no returns, too near and beyond 50 m dropped
  EXPECT_NEAR(s.points[0].p.x(), 0.0, 1e-12);
  EXPECT_NEAR(s.points[0].p.y(), -1.0, 1e-7);
  EXPECT_NEAR(s.points[0].bearing, -kPi / 2.0, 1e-12);
  const double a4 = -kPi / 2.0 + 4 * kPi / 180.0;
  EXPECT_NEAR(s.points[1].p.x(), 2.0 * std::cos(a4), 1e-7);
  EXPECT_NEAR(s.points[1].p.y(), 2.0 * std::sin(a4), 1e-7);
  // Along the beam sigma_range^2, across it (range sigma_bearing)^2.
  const Eigen::Vector2d u(std::cos(a4), std::sin(a4)), v(-u.y(), u.x());
  EXPECT_NEAR(u.dot(s.points[1].cov * u), config.sigma_range_m * config.sigma_range_m, 1e-12);
  EXPECT_NEAR(v.dot(s.points[1].cov * v), std::pow(2.0 * config.sigma_bearing_rad, 2), 1e-12);
  EXPECT_NEAR(u.dot(s.points[1].cov * v), 0.0, 1e-12);

  CarmenScanConfig far = config;
  far.max_range_m = 100.0;  // the record's own limit (no return at 81.83) still applies
  EXPECT_EQ(to_scan2(l, far).points.size(), 3u);
}

TEST(CarmenScan, PointsAreSortedByBearingWhenBeamsWrapAround) {
  CarmenLaser l;
  l.type = CarmenLaserType::kRobotLaser1;
  l.max_range_m = 30.0;
  l.start_angle_rad = kPi / 2.0;  // beams sweep from +90 deg past +180 deg
  l.angle_step_rad = kPi / 4.0;
  l.ranges = {1, 1, 1, 1, 1};
  const auto s = to_scan2(l);
  ASSERT_EQ(s.points.size(), 5u);
  for (std::size_t i = 1; i < s.points.size(); ++i)
    EXPECT_LE(s.points[i - 1].bearing, s.points[i].bearing);
  EXPECT_NEAR(s.points.front().bearing, -0.75 * kPi, 1e-9);  // the beam at 225 deg
  EXPECT_NEAR(s.points.back().bearing, kPi, 1e-9);
}

class CarmenFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("yawscan_carmen_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string put(const std::string& name, const std::string& bytes) {
    const std::string path = (dir_ / name).string();
    EXPECT_TRUE(write_file_atomic(path, bytes));
    return path;
  }
  fs::path dir_;
};

TEST_F(CarmenFiles, GzipIsToldByItsMagicNotItsName) {
  const std::string text = flaser(180, 3.0, 1, 2, 0.5, 7.0) + "ODOM 1 2 0.5 0 0 0 7.1 h 7.1\n";
  const std::string gz = gzip_bytes(text, dir_ / "scratch.gz");
  ASSERT_TRUE(is_gzip(gz));
  ASSERT_FALSE(is_gzip(text));
  for (const auto& path : {put("plain.log", text), put("plain-named.gz", text),
                           put("zipped.gz", gz), put("zipped-named.log", gz)}) {
    SCOPED_TRACE(path);
    const auto log = read_carmen_log(path);
    ASSERT_TRUE(log) << log.error().message;
    EXPECT_EQ(log->lasers.size(), 1u);
    EXPECT_EQ(log->odometry.size(), 1u);
    EXPECT_EQ(log->skipped_lines, 0u) << log->first_error;
    EXPECT_EQ(log->lasers[0].ranges.size(), 180u);
  }
}

TEST_F(CarmenFiles, ConcatenatedGzipMembersAreAllRead) {
  const std::string a = flaser(4, 1.0, 0, 0, 0, 1.0), b = flaser(4, 2.0, 0, 0, 0, 2.0);
  const std::string gz = gzip_bytes(a, dir_ / "a.gz") + gzip_bytes(b, dir_ / "b.gz");
  const auto text = gunzip(gz, "two.gz");
  ASSERT_TRUE(text) << text.error().message;
  EXPECT_EQ(*text, a + b);
}

TEST_F(CarmenFiles, TruncatedOrCorruptGzipIsAnErrorNamingThePath) {
  std::string text;
  for (int i = 0; i < 200; ++i) text += flaser(180, 1.0 + i * 0.01, i, 0, 0, i);
  const std::string gz = gzip_bytes(text, dir_ / "scratch.gz");
  const std::string cut = put("cut.log.gz", gz.substr(0, gz.size() / 2));
  const auto log = read_carmen_log(cut);
  ASSERT_FALSE(log);
  EXPECT_EQ(log.error().code, core::ErrorCode::kParse);
  EXPECT_NE(log.error().message.find(cut + ": truncated gzip data"), std::string::npos)
      << log.error().message;

  std::string bad = gz;
  for (std::size_t i = 20; i < 60; ++i) bad[i] = static_cast<char>(bad[i] ^ 0x5a);
  const auto corrupt = read_carmen_log(put("bad.gz", bad));
  ASSERT_FALSE(corrupt);
  EXPECT_EQ(corrupt.error().code, core::ErrorCode::kParse);
  EXPECT_NE(corrupt.error().message.find("gzip data"), std::string::npos)
      << corrupt.error().message;

  EXPECT_FALSE(gunzip(gz, "big.gz", 1000));  // inflating past the cap is refused
}

TEST_F(CarmenFiles, AMissingFileIsNotFoundWithItsPath) {
  const std::string path = (dir_ / "nope.log.gz").string();
  const auto log = read_carmen_log(path);
  ASSERT_FALSE(log);
  EXPECT_EQ(log.error().code, core::ErrorCode::kNotFound);
  EXPECT_NE(log.error().message.find(path), std::string::npos);
}

}  // namespace
}  // namespace yawscan::drivers::map2d
