// The point stream's recorder (yawscanctl record): sensor points become drive-frame clouds with
// the hello's mount, world points keep their coordinates, --scans counts whole scans only, and
// split mode keeps one cloud per completed scan with its start pose.
#include "yawscan/drivers/stream/stream_recorder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "yawscan/core/scanner_geometry.hpp"

namespace yawscan::drivers::stream {
namespace {

using Bytes = std::vector<std::uint8_t>;
constexpr double kPi = std::numbers::pi;

// Owns the bytes of the messages it hands out (decode() views them).
class Feed {
 public:
  Feed& points(std::uint64_t seq, std::uint32_t scan, std::uint32_t line, Frame frame,
               std::vector<WirePoint> pts, std::int64_t base = 1'000'000'000) {
    Bytes b;
    PointsWriter w(b);
    w.begin({seq, base, base + 5'000'000, scan, line, frame, 1});
    for (const auto& p : pts) w.add(p);
    w.finish();
    return add(std::move(b));
  }
  Feed& marker(MsgType type, std::uint64_t seq, std::uint32_t scan, Pose pose = {},
               std::int64_t time = 0) {
    Bytes b;
    encode(b, type, ScanMarker{seq, time, scan, 0, pose});
    return add(std::move(b));
  }
  Feed& gap(std::uint64_t first, std::uint64_t missed) {
    Bytes b;
    encode(b, Gap{first, missed, missed});
    return add(std::move(b));
  }
  void into(StreamRecorder& r) const {
    for (const auto& b : messages_) {
      auto d = decode(b);
      ASSERT_TRUE(d) << d.error().message;
      r.add(*d);
    }
  }

 private:
  Feed& add(Bytes b) {
    messages_.push_back(std::move(b));
    return *this;
  }
  std::vector<Bytes> messages_;
};

StreamDescription description() {
  StreamDescription d;
  d.mount.pattern = core::ScanPattern::kYawing;
  d.mount.drive_in_base.translation() = Eigen::Vector3d(0.1, 0.0, 0.55);
  d.mount.lms_in_drive = Eigen::Vector3d(0.0, 0.02, 0.1);
  d.mount.range_bias_m = 0.03;
  d.fov_deg = 180.0;
  d.resolution_deg = 1.0;
  return d;
}

RecorderConfig config(Frame frame, std::uint64_t scans = 0, bool split = false) {
  RecorderConfig c;
  c.frame = frame;
  c.description = description();
  c.scans = scans;
  c.split = split;
  return c;
}

WirePoint p(std::uint32_t dt, float a, float b, float c, float i = 0.5f) {
  return {dt, a, b, c, i};
}

TEST(StreamRecorder, SensorPointsKeepRThetaPhiAndLandInTheDriveFrame) {
  StreamRecorder r(config(Frame::kSensor));
  const float range = 2.5f, theta = 0.5f, phi = static_cast<float>(kPi / 4);
  Feed()
      .points(1, 3, 77, Frame::kSensor, {p(10, range, theta, phi, 0.25f), p(20, 4, 0, 0)})
      .into(r);
  auto clouds = r.finish();
  ASSERT_EQ(clouds.size(), 1u);
  const core::Cloud& c = clouds[0];
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.range_m[0], range);
  EXPECT_EQ(c.theta_rad[0], theta);
  EXPECT_EQ(c.phi_rad[0], phi);
  EXPECT_EQ(c.intensity[0], 0.25f);
  EXPECT_EQ(c.time_ns[0], 1'000'000'010);
  EXPECT_EQ(c.time_ns[1], 1'000'000'020);
  EXPECT_EQ(c.line[0], 77u);
  EXPECT_EQ(c.beam[0], 45);  // 45 deg at 1 deg, from 0
  EXPECT_EQ(c.index, 3u);
  // The wire's range is corrected already: the point is the range along the beam from the LMS.
  core::ScannerMount m = description().mount;
  m.range_bias_m = 0.0;
  const Eigen::Vector3d expected = core::point_in_drive(
      m, static_cast<double>(theta), static_cast<double>(phi), static_cast<double>(range));
  EXPECT_NEAR(c.sx[0], expected.x(), 1e-6);
  EXPECT_NEAR(c.sy[0], expected.y(), 1e-6);
  EXPECT_NEAR(c.sz[0], expected.z(), 1e-6);
  EXPECT_EQ(c.x[0], c.sx[0]);
  EXPECT_EQ(c.z[0], c.sz[0]);
  // Yawing, beam 0 points straight down from the LMS: r = 4 at theta 0.
  EXPECT_NEAR(c.sz[1], 0.1 - 4.0, 1e-6);
  EXPECT_NEAR(c.sy[1], 0.02, 1e-6);
  EXPECT_TRUE(c.mount.drive_in_base.isApprox(description().mount.drive_in_base));
  EXPECT_EQ(c.mount.range_bias_m, 0.03);
  EXPECT_EQ(c.origin.translation, Eigen::Vector3d::Zero());
  EXPECT_EQ(r.counts().points, 2u);
}

TEST(StreamRecorder, WorldPointsKeepXyzAndMarkTheUnknownFieldsNaN) {
  StreamRecorder r(config(Frame::kWorld));
  const Pose pose{std::cos(0.25), 0, 0, std::sin(0.25), 1.5, -2.0, 0.25};
  Feed()
      .marker(MsgType::kScanStart, 1, 4, pose, 900'000'000)
      .points(2, 4, 9, Frame::kWorld, {p(0, 1, 2, 3, 0.75f)})
      .points(3, 4, 10, Frame::kSensor, {p(0, 9, 9, 9)})  // another frame: skipped
      .into(r);
  auto clouds = r.finish();
  ASSERT_EQ(clouds.size(), 1u);
  const core::Cloud& c = clouds[0];
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c.x[0], 1.0f);
  EXPECT_EQ(c.y[0], 2.0f);
  EXPECT_EQ(c.z[0], 3.0f);
  EXPECT_EQ(c.intensity[0], 0.75f);
  EXPECT_TRUE(std::isnan(c.sx[0]) && std::isnan(c.sy[0]) && std::isnan(c.sz[0]));
  EXPECT_TRUE(std::isnan(c.range_m[0]) && std::isnan(c.theta_rad[0]) && std::isnan(c.phi_rad[0]));
  EXPECT_EQ(c.beam[0], 0);
  EXPECT_EQ(c.index, 4u);
  EXPECT_EQ(c.origin.translation, Eigen::Vector3d(1.5, -2.0, 0.25));
  EXPECT_NEAR(c.origin.rotation.z(), std::sin(0.25), 1e-15);
  EXPECT_EQ(c.origin.time, core::mono_from_ns(900'000'000));
  EXPECT_EQ(r.counts().skipped_points, 1u);
}

TEST(StreamRecorder, WorldCloudStartedByPointsTakesTheFirstScanStartsPose) {
  StreamRecorder r(config(Frame::kWorld));
  Feed()
      .points(1, 0, 1, Frame::kWorld, {p(0, 1, 1, 1)}, 5000)
      .marker(MsgType::kScanStart, 2, 1, Pose{1, 0, 0, 0, 7, 8, 9}, 6000)
      .marker(MsgType::kScanStart, 3, 2, Pose{1, 0, 0, 0, 1, 1, 1}, 7000)
      .into(r);
  auto clouds = r.finish();
  ASSERT_EQ(clouds.size(), 1u);
  EXPECT_EQ(clouds[0].index, 0u);
  EXPECT_EQ(clouds[0].origin.translation, Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(clouds[0].origin.time, core::mono_from_ns(6000));

  StreamRecorder none(config(Frame::kWorld));
  Feed().points(1, 0, 1, Frame::kWorld, {p(0, 1, 1, 1)}, 5000).into(none);
  EXPECT_EQ(none.finish().at(0).origin.time, core::mono_from_ns(5000));  // the first block's
}

TEST(StreamRecorder, ScansModeDropsPointsBeforeTheFirstStartAndStopsAfterTheLastEnd) {
  StreamRecorder r(config(Frame::kSensor, 2));
  Feed()
      .points(1, 0, 1, Frame::kSensor, {p(0, 1, 0, 0), p(1, 1, 0, 0)})  // mid-scan: dropped
      .marker(MsgType::kScanEnd, 2, 0)                                  // its end: not counted
      .marker(MsgType::kScanStart, 3, 1)
      .points(4, 1, 2, Frame::kSensor, {p(0, 1, 0, 0)})
      .marker(MsgType::kScanEnd, 5, 1)
      .marker(MsgType::kScanStart, 6, 2)
      .points(7, 2, 3, Frame::kSensor, {p(0, 1, 0, 0), p(1, 1, 0, 0), p(2, 1, 0, 0)})
      .into(r);
  EXPECT_FALSE(r.done());
  EXPECT_EQ(r.counts().complete_scans, 1u);
  Feed()
      .marker(MsgType::kScanEnd, 8, 2)
      .marker(MsgType::kScanStart, 9, 3)
      .points(10, 3, 4, Frame::kSensor, {p(0, 1, 0, 0)})
      .into(r);
  EXPECT_TRUE(r.done());
  EXPECT_EQ(r.counts().complete_scans, 2u);
  EXPECT_EQ(r.counts().points, 4u);
  EXPECT_EQ(r.counts().skipped_points, 3u);
  auto clouds = r.finish();
  ASSERT_EQ(clouds.size(), 1u);
  EXPECT_EQ(clouds[0].size(), 4u);
  EXPECT_EQ(clouds[0].index, 1u);
  EXPECT_EQ(r.counts().incomplete_scans, 0u);
}

TEST(StreamRecorder, DurationModeKeepsEveryPointWhateverTheScans) {
  StreamRecorder r(config(Frame::kSensor));
  Feed()
      .points(1, 0, 1, Frame::kSensor, {p(0, 1, 0, 0)})
      .marker(MsgType::kScanEnd, 2, 0)
      .marker(MsgType::kScanStart, 3, 1)
      .points(4, 1, 2, Frame::kSensor, {p(0, 1, 0, 0)})
      .into(r);
  EXPECT_FALSE(r.done());
  auto clouds = r.finish();
  ASSERT_EQ(clouds.size(), 1u);
  EXPECT_EQ(clouds[0].size(), 2u);
  EXPECT_EQ(clouds[0].index, 0u);  // the first block's scan
  EXPECT_EQ(r.counts().complete_scans, 0u);
  EXPECT_EQ(r.counts().incomplete_scans, 1u);  // scan 1 was still open
}

TEST(StreamRecorder, SplitKeepsOneCloudPerCompletedScanWithItsStartPose) {
  StreamRecorder r(config(Frame::kWorld, 0, true));
  const Pose first{1, 0, 0, 0, 1, 0, 0}, second{1, 0, 0, 0, 2, 0, 0};
  Feed()
      .points(1, 5, 1, Frame::kWorld, {p(0, 1, 1, 1)})  // before any start: skipped
      .marker(MsgType::kScanStart, 2, 6, first, 100)
      .points(3, 6, 2, Frame::kWorld, {p(0, 1, 1, 1), p(1, 2, 2, 2)})
      .marker(MsgType::kScanEnd, 4, 6)
      .points(5, 6, 3, Frame::kWorld, {p(0, 1, 1, 1)})  // after its end: skipped
      .marker(MsgType::kScanStart, 6, 7, second, 200)
      .points(7, 7, 4, Frame::kWorld, {p(0, 3, 3, 3)})
      .marker(MsgType::kScanEnd, 8, 7)
      .marker(MsgType::kScanStart, 9, 8, second, 300)
      .points(10, 8, 5, Frame::kWorld, {p(0, 4, 4, 4)})  // the recording stops in scan 8
      .into(r);
  auto scans = r.finish();
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].index, 6u);
  EXPECT_EQ(scans[0].size(), 2u);
  EXPECT_EQ(scans[0].origin.translation.x(), 1.0);
  EXPECT_EQ(scans[0].origin.time, core::mono_from_ns(100));
  EXPECT_EQ(scans[1].index, 7u);
  EXPECT_EQ(scans[1].size(), 1u);
  EXPECT_EQ(scans[1].x[0], 3.0f);
  EXPECT_EQ(scans[1].origin.translation.x(), 2.0);
  EXPECT_EQ(r.counts().complete_scans, 2u);
  EXPECT_EQ(r.counts().incomplete_scans, 1u);
  EXPECT_EQ(r.counts().points, 3u);
  EXPECT_EQ(r.counts().skipped_points, 3u);
}

TEST(StreamRecorder, SplitSensorScansHaveAnIdentityOrigin) {
  StreamRecorder r(config(Frame::kSensor, 1, true));
  Feed()
      .marker(MsgType::kScanStart, 1, 2, Pose{0, 1, 0, 0, 5, 5, 5}, 100)
      .points(2, 2, 1, Frame::kSensor, {p(0, 1, 0, 1)})
      .marker(MsgType::kScanEnd, 3, 2)
      .into(r);
  EXPECT_TRUE(r.done());
  auto scans = r.finish();
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].origin.translation, Eigen::Vector3d::Zero());
  EXPECT_EQ(scans[0].origin.rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_EQ(scans[0].origin.time, core::mono_from_ns(100));
}

TEST(StreamRecorder, AScanWhoseEndWasLostIsIncompleteAndNotWrittenWhenSplit) {
  StreamRecorder r(config(Frame::kWorld, 0, true));
  Feed()
      .marker(MsgType::kScanStart, 1, 1)
      .points(2, 1, 1, Frame::kWorld, {p(0, 1, 1, 1), p(0, 1, 1, 1)})
      .gap(3, 2)  // the points and scan 1's end
      .marker(MsgType::kScanStart, 5, 2)
      .points(6, 2, 3, Frame::kWorld, {p(0, 2, 2, 2)})
      .marker(MsgType::kScanEnd, 7, 2)
      .into(r);
  auto scans = r.finish();
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].index, 2u);
  EXPECT_EQ(r.counts().incomplete_scans, 1u);
  EXPECT_EQ(r.counts().scans_with_gaps, 0u);  // the gap was before scan 2
  EXPECT_EQ(r.counts().points, 1u);
  EXPECT_EQ(r.counts().skipped_points, 2u);
}

TEST(StreamRecorder, GapsAndSequenceJumpsInsideAScanAreCounted) {
  StreamRecorder r(config(Frame::kSensor, 0, true));
  Feed()
      .marker(MsgType::kScanStart, 1, 1)
      .gap(2, 3)
      .points(5, 1, 1, Frame::kSensor, {p(0, 1, 0, 0)})
      .marker(MsgType::kScanEnd, 6, 1)
      .marker(MsgType::kScanStart, 7, 2)
      .points(8, 2, 2, Frame::kSensor, {p(0, 1, 0, 0)})
      .marker(MsgType::kScanEnd, 9, 2)
      .marker(MsgType::kScanStart, 10, 3)
      .points(14, 3, 3, Frame::kSensor, {p(0, 1, 0, 0)})  // 11..13 lost without a gap message
      .marker(MsgType::kScanEnd, 15, 3)
      .into(r);
  EXPECT_EQ(r.counts().complete_scans, 3u);
  EXPECT_EQ(r.counts().scans_with_gaps, 2u);
  EXPECT_EQ(r.finish().size(), 3u);
}

}  // namespace
}  // namespace yawscan::drivers::stream
