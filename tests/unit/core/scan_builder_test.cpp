// ScanBuilder: lines become clouds cut exactly at each turn of the drive (2 pi yawing, pi yawing
// top) in either direction; partial scans skipped or kept; the sink's lack of clouds and full
// clouds counted; the per-line track, line indices, origin and scan numbers.
#include "yawscan/core/scan_builder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

namespace yawscan::core {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A pool of reserved clouds. finish() keeps a copy and (with `recycle`) gives the cloud back to
// the pool, as the daemon's mapper does once it has written it; discard() gives it back.
class VectorSink : public CloudSink {
 public:
  explicit VectorSink(std::size_t clouds, std::size_t points = 10'000, std::size_t lines = 1'000) {
    for (std::size_t i = 0; i < clouds; ++i) {
      storage_.push_back(std::make_unique<Cloud>());
      storage_.back()->reserve(points, lines);
      free_.push_back(storage_.back().get());
    }
  }
  Cloud* acquire() override {
    if (free_.empty()) return nullptr;
    Cloud* c = free_.back();
    free_.pop_back();
    c->clear();
    return c;
  }
  void finish(Cloud* cloud) override {
    finished.push_back(*cloud);
    if (recycle) free_.push_back(cloud);
  }
  void discard(Cloud* cloud) override {
    ++discarded;
    free_.push_back(cloud);
  }

  std::vector<Cloud> finished;
  int discarded = 0;
  bool recycle = true;

 private:
  std::vector<std::unique_ptr<Cloud>> storage_;
  std::vector<Cloud*> free_;
};

// Feeds lines with 3 points each. Every point carries its line's drive angle in degrees in
// world.x and the line's number in world.y; the line's pose has the line number as x (the first
// beam's: as y), so that the clouds can be checked line by line.
struct Feeder {
  ScanBuilder& builder;
  CloudSink& sink;
  std::uint32_t count = 0;
  std::size_t points_per_line = 3;

  void line(double drive_deg) {
    std::vector<CloudPoint> points(points_per_line);
    for (std::size_t j = 0; j < points.size(); ++j) {
      points[j].world = {static_cast<float>(drive_deg), static_cast<float>(count), 0.0f};
      points[j].beam = static_cast<std::uint16_t>(j);
      points[j].line = 999;  // overwritten by the builder
      points[j].time =
          mono_from_ns(1'000'000 * static_cast<std::int64_t>(count) + static_cast<std::int64_t>(j));
    }
    StampedPose mid, first;
    mid.time = first.time = mono_from_ns(1'000'000 * static_cast<std::int64_t>(count));
    mid.translation = {static_cast<double>(count), 0.0, 0.0};
    first.translation = {0.0, static_cast<double>(count), 0.0};
    builder.add_line(points, drive_deg * kDeg, mid, first, sink);
    ++count;
  }
  // Lines every `step` degrees from `from` while before `to`.
  void sweep(double from, double to, double step = 1.0) {
    for (double a = from; step > 0 ? a < to : a > to; a += step) line(a);
  }
};

ScanBuilderConfig config(ScanPattern pattern = ScanPattern::kYawing, bool keep_partial = false) {
  ScanBuilderConfig c;
  c.mount.pattern = pattern;
  c.mount.range_bias_m = 0.0123;  // to see the mount copied into the cloud
  c.keep_partial = keep_partial;
  return c;
}

// Checks that `c` holds the lines whose angle lies in [lo, hi) degrees, each whole, in order.
void expect_scan(const Cloud& c, double lo_deg, double hi_deg, std::size_t lines) {
  ASSERT_EQ(c.track.size(), lines);
  ASSERT_EQ(c.size(), 3 * lines);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_GE(c.x[i], lo_deg);
    EXPECT_LT(c.x[i], hi_deg);
    EXPECT_EQ(c.line[i], i / 3);  // the line's index in the scan
    EXPECT_EQ(c.beam[i], i % 3);
    // The track's pose for this line is the one passed with it.
    EXPECT_EQ(c.track[c.line[i]].translation.x(), static_cast<double>(c.y[i]));
  }
  const auto first_line = static_cast<double>(c.y[0]);
  EXPECT_EQ(c.origin.translation.y(), first_line);  // the first line's first-beam pose
  EXPECT_EQ(c.start, c.point(0).time);
  EXPECT_EQ(c.end, c.point(c.size() - 1).time);
  EXPECT_EQ(c.pattern, c.mount.pattern);
  EXPECT_EQ(c.mount.range_bias_m, 0.0123);
}

TEST(ScanBuilder, SkipsThePartialFirstScanAndFinishesExactlyAtEachFullTurn) {
  ScanBuilder b(config());
  VectorSink sink(3);
  Feeder f{b, sink};
  f.sweep(100.5, 360.0);  // the partial first turn
  EXPECT_TRUE(sink.finished.empty());
  f.sweep(360.5, 720.0);
  EXPECT_TRUE(sink.finished.empty());  // the turn is not over before a line of the next one
  f.line(720.5);
  ASSERT_EQ(sink.finished.size(), 1u);
  f.sweep(721.5, 1080.0);
  EXPECT_EQ(sink.finished.size(), 1u);
  f.line(1080.5);
  ASSERT_EQ(sink.finished.size(), 2u);
  expect_scan(sink.finished[0], 360, 720, 360);
  expect_scan(sink.finished[1], 720, 1080, 360);
  EXPECT_EQ(sink.finished[0].index, 0u);
  EXPECT_EQ(sink.finished[1].index, 1u);
  EXPECT_EQ(sink.discarded, 0);
  EXPECT_EQ(b.stats().scans, 2u);
  EXPECT_EQ(b.stats().partial, 1u);
  EXPECT_EQ(b.stats().points, 3u * (360 + 360 + 1));
  EXPECT_EQ(b.stats().no_cloud_points, 0u);
  EXPECT_EQ(b.stats().full_points, 0u);
}

TEST(ScanBuilder, ALineExactlyOnTheTurnBelongsToTheNewScan) {
  ScanBuilder b(config());
  VectorSink sink(3);
  Feeder f{b, sink};
  f.sweep(350.0, 720.0);  // 350 .. 719: the line at 360 starts scan 1
  f.line(720.0);
  ASSERT_EQ(sink.finished.size(), 1u);
  expect_scan(sink.finished[0], 360, 720, 360);
  EXPECT_EQ(sink.finished[0].x.front(), 360.0f);
}

TEST(ScanBuilder, KeepPartialHandsOnThePartialFirstAndLastScans) {
  ScanBuilder b(config(ScanPattern::kYawing, true));
  VectorSink sink(3);
  Feeder f{b, sink};
  f.sweep(100.5, 720.0);
  f.line(720.5);
  ASSERT_EQ(sink.finished.size(), 2u);
  expect_scan(sink.finished[0], 100, 360, 260);  // partial, handed on
  expect_scan(sink.finished[1], 360, 720, 360);
  EXPECT_EQ(b.stats().scans, 1u);
  EXPECT_EQ(b.stats().partial, 1u);
  b.flush(sink);  // the scan in progress (one line) is handed on too
  ASSERT_EQ(sink.finished.size(), 3u);
  expect_scan(sink.finished[2], 720, 1080, 1);
  EXPECT_EQ(b.stats().partial, 2u);
  EXPECT_EQ(sink.discarded, 0);
  EXPECT_LT(sink.finished[0].index, sink.finished[1].index);
  EXPECT_LT(sink.finished[1].index, sink.finished[2].index);
}

TEST(ScanBuilder, TurningBackwardsFinishesAtEachTurnToo) {
  ScanBuilder b(config());
  VectorSink sink(3);
  Feeder f{b, sink};
  f.sweep(-100.5, -360.0, -1.0);  // scan -1, partial
  f.sweep(-360.5, -720.0, -1.0);  // scan -2: from -360 down to -720
  EXPECT_TRUE(sink.finished.empty());
  f.line(-720.5);
  ASSERT_EQ(sink.finished.size(), 1u);
  expect_scan(sink.finished[0], -720, -360, 360);
  EXPECT_EQ(sink.finished[0].x.front(), -360.5f);  // in the order measured
  EXPECT_EQ(b.stats().scans, 1u);
  EXPECT_EQ(b.stats().partial, 1u);
}

TEST(ScanBuilder, YawingTopScansAreHalfATurn) {
  ScanBuilder b(config(ScanPattern::kYawingTop));
  VectorSink sink(3);
  Feeder f{b, sink};
  f.sweep(10.5, 540.0);  // scans 0 (partial), 1 [180, 360), 2 [360, 540)
  f.line(540.5);
  ASSERT_EQ(sink.finished.size(), 2u);
  expect_scan(sink.finished[0], 180, 360, 180);
  expect_scan(sink.finished[1], 360, 540, 180);
  EXPECT_EQ(sink.finished[0].pattern, ScanPattern::kYawingTop);
  // Backwards as well.
  ScanBuilder back(config(ScanPattern::kYawingTop));
  VectorSink sink2(3);
  Feeder g{back, sink2};
  g.sweep(170.5, -180.0, -1.0);
  g.line(-180.5);
  ASSERT_EQ(sink2.finished.size(), 1u);
  expect_scan(sink2.finished[0], -180, 0, 180);
}

TEST(ScanBuilder, AJumpOfSeveralTurnsLeavesTheScansAroundItPartial) {
  ScanBuilder b(config());
  VectorSink sink(3);
  Feeder f{b, sink};
  f.sweep(300.5, 500.0);    // scan 0 partial, scan 1 begun at its boundary
  f.sweep(1500.5, 1800.0);  // a gap: scan 1 left unfinished, scan 4 begun mid-turn
  EXPECT_TRUE(sink.finished.empty());
  EXPECT_EQ(sink.discarded, 1);      // scan 1
  EXPECT_EQ(b.stats().partial, 3u);  // scan 0, scan 1, scan 4
  f.sweep(1800.5, 2160.0);           // scan 5, complete
  f.line(2160.5);
  ASSERT_EQ(sink.finished.size(), 1u);
  expect_scan(sink.finished[0], 1800, 2160, 360);
  EXPECT_EQ(b.stats().scans, 1u);
  EXPECT_EQ(b.stats().partial, 3u);
}

TEST(ScanBuilder, TheDriveTurningBackLeavesTheScanItLeavesPartial) {
  ScanBuilder b(config());
  VectorSink sink(3);
  Feeder f{b, sink};
  f.sweep(300.5, 370.0);      // scan 0 partial; scan 1 begun at 360 (up to 369.5)
  f.sweep(369.5, 0.0, -1.0);  // back through 360: scan 1 never reached 720; scan 0 from the top
  EXPECT_TRUE(sink.finished.empty());
  EXPECT_EQ(sink.discarded, 1);  // scan 1
  f.line(-0.5);
  ASSERT_EQ(sink.finished.size(), 1u);
  expect_scan(sink.finished[0], 0, 360, 360);  // 359.5 down to 0.5: a whole turn
  EXPECT_EQ(sink.finished[0].x.front(), 359.5f);
  EXPECT_EQ(b.stats().scans, 1u);
  EXPECT_EQ(b.stats().partial, 2u);  // scan 0 at the start, scan 1
}

TEST(ScanBuilder, NoFreeCloudCountsTheLostPoints) {
  ScanBuilder b(config());
  VectorSink sink(1);
  sink.recycle = false;  // the one cloud is not given back
  Feeder f{b, sink};
  f.sweep(300.5, 720.0);  // scan 0 partial (not counted as lost), scan 1 in the cloud
  f.sweep(720.5, 800.0);  // scan 2: no cloud
  ASSERT_EQ(sink.finished.size(), 1u);
  EXPECT_EQ(b.stats().no_cloud_points, 3u * 80);
  EXPECT_EQ(b.stats().points, 3u * 360);
  f.sweep(800.5, 1080.0);
  f.line(1080.5);
  EXPECT_EQ(sink.finished.size(), 1u);  // scan 2 had no cloud: nothing to finish
  EXPECT_EQ(b.stats().no_cloud_points, 3u * 361);
}

TEST(ScanBuilder, NoFreeCloudCountsTheLostPointsOfAKeptPartialScan) {
  ScanBuilder b(config(ScanPattern::kYawing, true));
  VectorSink sink(0);
  Feeder f{b, sink};
  f.sweep(300.5, 360.0);  // partial but to be kept: its points are lost for lack of a cloud
  EXPECT_EQ(b.stats().no_cloud_points, 3u * 60);
  EXPECT_EQ(b.stats().points, 0u);
}

TEST(ScanBuilder, AFullCloudCountsTheRefusedPoints) {
  ScanBuilder b(config());
  VectorSink sink(2, 100, 1000);  // room for 100 points only
  Feeder f{b, sink};
  f.sweep(350.5, 720.0);
  f.line(720.5);
  ASSERT_EQ(sink.finished.size(), 1u);
  const Cloud& c = sink.finished[0];
  EXPECT_EQ(c.size(), 100u);
  EXPECT_EQ(c.dropped, 3u * 360 - 100);
  EXPECT_EQ(c.track.size(), 360u);  // the track is kept whole
  EXPECT_EQ(b.stats().full_points, 3u * 360 - 100);
  EXPECT_EQ(b.stats().points, 100u + 3);
}

TEST(ScanBuilder, FlushGivesBackTheScanInProgressAndTheNextStartsPartial) {
  ScanBuilder b(config());
  VectorSink sink(2);
  Feeder f{b, sink};
  f.sweep(300.5, 400.0);  // scan 1 in progress
  b.flush(sink);
  EXPECT_EQ(sink.discarded, 1);
  EXPECT_TRUE(sink.finished.empty());
  EXPECT_EQ(b.stats().partial, 2u);
  b.flush(sink);  // nothing in progress: nothing happens
  EXPECT_EQ(sink.discarded, 1);
  EXPECT_EQ(b.stats().partial, 2u);
  f.sweep(400.5, 720.0);  // after a flush the scan resumed mid-turn is partial
  f.sweep(720.5, 1080.0);
  f.line(1080.5);
  ASSERT_EQ(sink.finished.size(), 1u);
  expect_scan(sink.finished[0], 720, 1080, 360);
  EXPECT_EQ(b.stats().partial, 3u);
}

TEST(ScanBuilder, AnEmptyLineChangesNothing) {
  ScanBuilder b(config());
  VectorSink sink(2);
  Feeder f{b, sink};
  f.sweep(300.5, 400.0);
  b.add_line({}, 800 * kDeg, StampedPose{}, StampedPose{}, sink);  // would be a jump
  f.sweep(400.5, 720.0);
  f.line(720.5);
  ASSERT_EQ(sink.finished.size(), 1u);
  expect_scan(sink.finished[0], 360, 720, 360);
}

TEST(ScanBuilder, ScanOfIsTheTurnTheAngleLiesIn) {
  const ScanBuilder yawing(config());
  EXPECT_EQ(yawing.scan_of(0.0), 0);
  EXPECT_EQ(yawing.scan_of(2 * std::numbers::pi - 1e-9), 0);
  EXPECT_EQ(yawing.scan_of(2 * std::numbers::pi), 1);
  EXPECT_EQ(yawing.scan_of(-1e-9), -1);
  const ScanBuilder top(config(ScanPattern::kYawingTop));
  EXPECT_EQ(top.scan_of(3.5), 1);
  EXPECT_EQ(top.scan_of(-3.5), -2);
}

}  // namespace
}  // namespace yawscan::core

namespace yawscan::core {
namespace {

TEST(ScanBuilder, LinesBeyondTheTrackCapacityAreDroppedAndCounted) {
  VectorSink sink(2, 10'000, 100);  // room for 100 lines per cloud
  ScanBuilder builder(config());
  Feeder feed{builder, sink};
  feed.sweep(350.0, 720.0, 2.0);  // the partial first scan, then 180 lines of scan 1
  feed.line(720.0);               // finishes scan 1
  ASSERT_EQ(sink.finished.size(), 1u);
  const Cloud& c = sink.finished[0];
  EXPECT_EQ(c.track.size(), 100u);
  EXPECT_EQ(c.size(), 300u);
  EXPECT_EQ(c.dropped, 80u * 3u);
  EXPECT_EQ(builder.stats().full_points, 80u * 3u);
  for (std::size_t i = 0; i < c.size(); ++i) EXPECT_LT(c.line[i], 100u);
}

}  // namespace
}  // namespace yawscan::core
