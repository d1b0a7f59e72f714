// What a stream client counts (stream stats, the load tool), and the hello's description: gaps
// told by the server and sequence jumps nothing explained, latency from received_ns, the last
// status; the mount read from the description as the daemon makes it.
#include "yawscan/drivers/stream/stream_meter.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <numbers>
#include <vector>

#include "yawscan/drivers/stream/stream_description.hpp"

namespace yawscan::drivers::stream {
namespace {

using Bytes = std::vector<std::uint8_t>;
using std::chrono::microseconds;

Bytes points(std::uint64_t seq, std::int64_t received_ns, std::size_t n) {
  Bytes b;
  PointsWriter w(b);
  w.begin({seq, received_ns - 1000, received_ns, 1, 1, Frame::kSensor, 1});
  for (std::size_t i = 0; i < n; ++i) w.add({0, 1, 1, 1, 1});
  w.finish();
  return b;
}

template <class M>
Bytes bytes_of(const M& m) {
  Bytes b;
  encode(b, m);
  return b;
}

Bytes marker(MsgType type, std::uint64_t seq) {
  Bytes b;
  encode(b, type, ScanMarker{seq, 0, 1, 0, {}});
  return b;
}

void add(StreamMeter& m, const Bytes& b, std::int64_t receipt_ns = 0) {
  auto d = decode(b);
  ASSERT_TRUE(d) << d.error().message;
  m.add(*d, core::mono_from_ns(receipt_ns));
}

TEST(StreamMeter, CountsBlocksPointsAndScans) {
  StreamMeter m;
  add(m, marker(MsgType::kScanStart, 10));
  add(m, points(11, 0, 3));
  add(m, points(12, 0, 0));
  add(m, marker(MsgType::kScanEnd, 13));
  const auto& c = m.counts();
  EXPECT_EQ(c.messages, 4u);
  EXPECT_EQ(c.blocks, 2u);
  EXPECT_EQ(c.points, 3u);
  EXPECT_EQ(c.scan_starts, 1u);
  EXPECT_EQ(c.scan_ends, 1u);
  EXPECT_EQ(c.gaps(), 0u);
}

TEST(StreamMeter, AGapMessageExplainsTheSequenceJumpAfterIt) {
  StreamMeter m;
  add(m, points(5, 0, 1));
  add(m, bytes_of(Gap{6, 4, 4}));
  add(m, points(10, 0, 1));
  EXPECT_EQ(m.counts().gap_messages, 1u);
  EXPECT_EQ(m.counts().missed, 4u);
  EXPECT_EQ(m.counts().seq_jumps, 0u);
  EXPECT_EQ(m.counts().gaps(), 1u);
  EXPECT_EQ(m.counts().all_missed(), 4u);
}

TEST(StreamMeter, UnexplainedJumpsAndBackwardsSequencesAreCounted) {
  StreamMeter m;
  add(m, points(1, 0, 1));
  add(m, marker(MsgType::kScanStart, 4));  // 2 and 3 lost without a word
  add(m, points(2, 0, 1));                 // older than the one before
  add(m, bytes_of(Gap{6, 1, 1}));          // 3..5 jumped over before the told gap
  add(m, points(7, 0, 1));
  const auto& c = m.counts();
  EXPECT_EQ(c.seq_jumps, 2u);
  EXPECT_EQ(c.jump_missed, 2u + 3u);
  EXPECT_EQ(c.seq_backwards, 1u);
  EXPECT_EQ(c.gap_messages, 1u);
  EXPECT_EQ(c.all_missed(), 6u);
}

TEST(StreamMeter, LatencyIsFromTheTelegramToTheReceiptPerBlock) {
  StreamMeter m;
  for (int i = 0; i < 99; ++i)
    add(m, points(static_cast<std::uint64_t>(i), 1'000'000, 1), 1'200'000);
  add(m, points(99, 1'000'000, 1), 6'000'000);  // one block 5 ms late
  add(m, points(100, 0, 1), 9'000'000'000);     // no telegram time: not measured
  const auto l = m.latency();
  EXPECT_EQ(l.count, 100u);
  const core::Nanos bin = microseconds(2);  // percentiles are a bin's upper edge
  EXPECT_GE(l.p50, microseconds(200));
  EXPECT_LE(l.p50, microseconds(200) + bin);
  EXPECT_LE(l.p99, microseconds(200) + bin);
  EXPECT_EQ(l.max, std::chrono::duration_cast<core::Nanos>(microseconds(5000)));
}

TEST(StreamMeter, KeepsTheLastStatusAndErrorAndResets) {
  StreamMeter m;
  add(m, bytes_of(Status{1, 2, 3, 4, 5, 6, 7, 8}));
  add(m, bytes_of(Status{9, 2, 3, 4, 5, 6, 7, 16}));
  const Bytes e = bytes_of(ErrorMsg{ErrorCode::kIdle, "idle"});
  add(m, e);
  ASSERT_TRUE(m.last_status());
  EXPECT_EQ(m.last_status()->server_time_ns, 9);
  EXPECT_EQ(m.last_status()->clients, 16u);
  EXPECT_EQ(m.counts().statuses, 2u);
  EXPECT_EQ(m.last_error(), "idle");
  m.reset();
  EXPECT_EQ(m.counts().messages, 0u);
  EXPECT_FALSE(m.last_status());
  add(m, points(50, 0, 1));  // a new connection's sequence starts anywhere
  EXPECT_EQ(m.counts().gaps(), 0u);
}

TEST(StreamDescription, ReadsTheMountAsTheDaemonMakesIt) {
  auto d = parse_description(R"({
    "daemon": "0.1.0",
    "sensor": {"model": "LMS291", "variant": "100x0.5", "fov_deg": 100, "resolution_deg": 0.5,
               "line_rate_hz": 37.5},
    "pattern": {"name": "yawing_top", "drive_step_deg": 2},
    "mount": {"drive_x_m": 0.1, "drive_y_m": -0.2, "drive_z_m": 0.55, "drive_yaw_deg": 90,
              "axis_roll_deg": 0, "axis_pitch_deg": 0, "lms_x_m": 0.01, "lms_y_m": 0.02,
              "lms_z_m": 0.1, "range_bias_m": 0.03, "zero_offset_deg": 12},
    "frames": ["sensor", "world"], "clock": "CLOCK_MONOTONIC"})");
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_EQ(d->daemon, "0.1.0");
  EXPECT_EQ(d->variant, "100x0.5");
  EXPECT_EQ(d->fov_deg, 100.0);
  EXPECT_EQ(d->line_rate_hz, 37.5);
  EXPECT_EQ(d->drive_step_deg, 2.0);
  EXPECT_EQ(d->mount.pattern, core::ScanPattern::kYawingTop);
  EXPECT_EQ(d->mount.range_bias_m, 0.03);
  EXPECT_EQ(d->zero_offset_deg, 12.0);
  EXPECT_EQ(d->mount.lms_in_drive, Eigen::Vector3d(0.01, 0.02, 0.1));
  // Drive yaw 90 deg: the drive's x axis is the base's y axis.
  const Eigen::Vector3d x = d->mount.drive_in_base * Eigen::Vector3d::UnitX();
  EXPECT_TRUE(x.isApprox(Eigen::Vector3d(0.1, 0.8, 0.55), 1e-12)) << x.transpose();
  EXPECT_EQ(d->frames, (std::vector<std::string>{"sensor", "world"}));
  // 40 deg is the 100 deg fan's first beam; 41 deg the third at 0.5 deg.
  EXPECT_EQ(beam_index(*d, 40.0 * std::numbers::pi / 180), 0);
  EXPECT_EQ(beam_index(*d, 41.0 * std::numbers::pi / 180), 2);
  EXPECT_EQ(beam_index(*d, 10.0 * std::numbers::pi / 180), 0);  // clamped
}

TEST(StreamDescription, MissingKeysKeepTheirDefaults) {
  auto d = parse_description(R"({"mount": {"drive_z_m": 0.5}, "future": [1, 2]})");
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_EQ(d->pattern, "yawing");
  EXPECT_EQ(d->fov_deg, 180.0);
  EXPECT_EQ(d->mount.drive_in_base.translation(), Eigen::Vector3d(0, 0, 0.5));
  EXPECT_TRUE(d->mount.drive_in_base.linear().isIdentity());
  EXPECT_TRUE(d->frames.empty());
}

TEST(StreamDescription, WrongTypesAndNonObjectsAreRefused) {
  for (const char* bad : {"", "[1]", "{", R"({"mount": {"drive_x_m": "0.1"}})", R"({"daemon": 1})",
                          R"({"pattern": {"name": "spiral"}})"}) {
    auto d = parse_description(bad);
    ASSERT_FALSE(d) << bad;
    EXPECT_EQ(d.error().code, core::ErrorCode::kParse);
  }
}

}  // namespace
}  // namespace yawscan::drivers::stream
