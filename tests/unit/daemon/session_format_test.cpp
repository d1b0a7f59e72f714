// The session recording codec: every record kind round-trips exactly, and damaged files give a
// clear error instead of records.
#include "yawscan/daemon/session_format.hpp"

#include <gtest/gtest.h>

namespace yawscan::daemon {
namespace {

LmsLine sample_line() {
  LmsLine l;
  l.seq = 42;
  l.received = core::mono_from_ns(5'000'000'123);
  l.timing.sweep_end = core::mono_from_ns(4'980'000'000);
  l.timing.raw_jitter = core::Nanos{1234};
  l.timing.period = core::Nanos{13'333'000};
  l.timing.revolution = 77;
  l.timing.revolutions = 2;
  l.timing.start_deg = 0.0;
  l.timing.step_deg = 0.5;
  l.timing.restarted = true;
  l.count.values = 361;
  l.count.units = drivers::lms::Units::kMm;
  l.mode = drivers::lms::MeasuringMode::k8mReflectivity8;
  l.status = 0x10;
  for (std::size_t i = 0; i < 361; ++i) l.raw[i] = static_cast<std::uint16_t>(i * 97);
  return l;
}

std::string recording() {
  std::string bytes = encode_session_header("lms: {baud: 500000}\n");
  encode_session_record(DriveSample{core::mono_from_ns(1), 99, 1.25, 3, 2}, bytes);
  encode_session_record(IndexEdge{core::mono_from_ns(2), true, 7}, bytes);
  encode_session_record(WheelSample{core::mono_from_ns(3), 0.5, -0.25, 1, 0}, bytes);
  encode_session_record(GyroSample{core::mono_from_ns(4), 0.125, true, 1}, bytes);
  encode_session_record(InclineSample{core::mono_from_ns(5), 0.01, -0.02, true}, bytes);
  encode_session_record(sample_line(), bytes);
  encode_session_record(StepMark{core::mono_from_ns(6)}, bytes);
  encode_session_record(LostMark{3}, bytes);
  return bytes;
}

TEST(SessionFormat, EveryRecordKindRoundTripsExactly) {
  const std::string bytes = recording();
  auto reader = SessionReader::open(bytes);
  ASSERT_TRUE(reader.has_value()) << reader.error().message;
  EXPECT_EQ(reader->config_yaml(), "lms: {baud: 500000}\n");
  SessionRecord r;
  ASSERT_TRUE(*reader->next(r));
  const auto& d = std::get<DriveSample>(r);
  EXPECT_EQ(core::to_ns(d.received), 1);
  EXPECT_EQ(d.drive_us, 99u);
  EXPECT_EQ(d.angle_rad, 1.25);
  EXPECT_EQ(d.status, 3);
  EXPECT_EQ(d.lost_before, 2u);
  ASSERT_TRUE(*reader->next(r));
  EXPECT_EQ(std::get<IndexEdge>(r).seq, 7u);
  ASSERT_TRUE(*reader->next(r));
  EXPECT_EQ(std::get<WheelSample>(r).right_m, -0.25);
  ASSERT_TRUE(*reader->next(r));
  EXPECT_EQ(std::get<GyroSample>(r).yaw_rate_rad_s, 0.125);
  ASSERT_TRUE(*reader->next(r));
  EXPECT_EQ(std::get<InclineSample>(r).roll_rad, -0.02);
  ASSERT_TRUE(*reader->next(r));
  const LmsLine& l = std::get<LmsLine>(r);
  const LmsLine want = sample_line();
  EXPECT_EQ(l.seq, want.seq);
  EXPECT_EQ(l.received, want.received);
  EXPECT_EQ(l.timing.sweep_end, want.timing.sweep_end);
  EXPECT_EQ(l.timing.period, want.timing.period);
  EXPECT_EQ(l.timing.revolutions, 2);
  EXPECT_EQ(l.timing.step_deg, 0.5);
  EXPECT_TRUE(l.timing.restarted);
  EXPECT_EQ(l.count.values, 361);
  EXPECT_EQ(l.count.units, drivers::lms::Units::kMm);
  EXPECT_EQ(l.mode, want.mode);
  EXPECT_EQ(l.status, 0x10);
  EXPECT_TRUE(std::equal(l.raw.begin(), l.raw.begin() + 361, want.raw.begin()));
  ASSERT_TRUE(*reader->next(r));
  EXPECT_EQ(core::to_ns(std::get<StepMark>(r).now), 6);
  ASSERT_TRUE(*reader->next(r));
  EXPECT_EQ(std::get<LostMark>(r).records, 3u);
  auto end = reader->next(r);
  ASSERT_TRUE(end.has_value());
  EXPECT_FALSE(*end);
}

TEST(SessionFormat, AFileWithoutTheMagicIsRefused) {
  auto reader = SessionReader::open("YAWSESS0 whatever");
  ASSERT_FALSE(reader.has_value());
  EXPECT_NE(reader.error().message.find("magic"), std::string::npos);
}

TEST(SessionFormat, EveryTruncationIsAnErrorOrACleanEndNeverARecordPastIt) {
  const std::string bytes = recording();
  const std::size_t header = encode_session_header("lms: {baud: 500000}\n").size();
  for (std::size_t cut = 0; cut < bytes.size(); ++cut) {
    auto reader = SessionReader::open(std::string_view(bytes).substr(0, cut));
    if (!reader) {
      EXPECT_LT(cut, header);
      continue;
    }
    SessionRecord r;
    std::size_t records = 0;
    for (;;) {
      auto more = reader->next(r);
      if (!more) {
        EXPECT_NE(more.error().message.find("truncated"), std::string::npos);
        break;
      }
      if (!*more) break;
      ++records;
      ASSERT_LE(reader->offset(), cut);
    }
    EXPECT_LE(records, 8u);
  }
}

TEST(SessionFormat, AnUnknownRecordTypeIsMalformed) {
  std::string bytes = encode_session_header("");
  bytes += std::string("\x63\x01\x00\x00", 4);
  auto reader = SessionReader::open(bytes);
  ASSERT_TRUE(reader.has_value());
  SessionRecord r;
  auto more = reader->next(r);
  ASSERT_FALSE(more.has_value());
  EXPECT_NE(more.error().message.find("malformed"), std::string::npos);
}

}  // namespace
}  // namespace yawscan::daemon
