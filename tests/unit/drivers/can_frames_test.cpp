// The CAN codecs: round trips, refusal of frames of the wrong shape, little-endian layouts as
// documented, sequence counters that wrap, and wheel counters that wrap.
#include <gtest/gtest.h>

#include "yawscan/drivers/can/base_frames.hpp"
#include "yawscan/drivers/can/scan_drive_frames.hpp"
#include "yawscan/drivers/can/sequence.hpp"

namespace yawscan::drivers::can {
namespace {

TEST(CanFrames, EncoderFrameRoundTripsWithTheDocumentedLayout) {
  const EncoderFrame e{0x3FFF, 0xFFFFFFF0u, 255, EncoderFrame::kEnabled | EncoderFrame::kEncoderOk};
  const can_frame f = encode(e, 0x181);
  EXPECT_EQ(f.can_id, 0x181u);
  ASSERT_EQ(f.len, 8);
  // docs/protocols.md: count u16 LE, drive_us u32 LE, seq, status.
  EXPECT_EQ(f.data[0], 0xFF);
  EXPECT_EQ(f.data[1], 0x3F);
  EXPECT_EQ(f.data[2], 0xF0);
  EXPECT_EQ(f.data[5], 0xFF);
  EXPECT_EQ(f.data[6], 255);
  EXPECT_EQ(f.data[7], 0x03);
  EXPECT_EQ(decode_encoder(f), e);
}

TEST(CanFrames, EveryBaseFrameRoundTrips) {
  const WheelsFrame w{0xABCDEF, 0x000102, 7, WheelsFrame::kMotorsOn};
  EXPECT_EQ(decode_wheels(encode(w, 0x201)), w);
  const GyroFrame g{-1234567, 9, GyroFrame::kValid};
  EXPECT_EQ(decode_gyro(encode(g, 0x202)), g);
  const InclineFrame i{-32768, 32767, 3, InclineFrame::kValid};
  EXPECT_EQ(decode_incline(encode(i, 0x203)), i);
  const SonarFrame s{6, {1234, SonarFrame::kNoEcho, 0}, 200};
  EXPECT_EQ(decode_sonar(encode(s, 0x204)), s);
  const VelocityCommand v{-1500, 750, 1, VelocityCommand::kDrive};
  EXPECT_EQ(decode_velocity(encode(v, 0x101)), v);
  const EstopCommand e{false, 42};
  EXPECT_EQ(decode_estop(encode(e, 0x080)), e);
}

TEST(CanFrames, WheelCountsAreTruncatedTo24Bits) {
  const WheelsFrame w{0x12345678, 0xFF000001, 0, 0};
  const auto d = decode_wheels(encode(w, 0x201));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->left, 0x345678u);
  EXPECT_EQ(d->right, 0x000001u);
}

TEST(CanFrames, FramesOfTheWrongShapeAreRefused) {
  can_frame f = encode(EncoderFrame{}, 0x181);
  f.len = 7;
  EXPECT_FALSE(decode_encoder(f));
  f = encode(EncoderFrame{}, 0x181);
  f.can_id |= CAN_RTR_FLAG;
  EXPECT_FALSE(decode_encoder(f));
  f = encode(GyroFrame{}, 0x202);
  f.can_id |= CAN_ERR_FLAG;
  EXPECT_FALSE(decode_gyro(f));
  f = encode(GyroFrame{}, 0x202);
  f.len = 8;
  EXPECT_FALSE(decode_gyro(f));
}

TEST(CanFrames, OnlyTheTwoMagicBytesEngageOrReleaseTheEmergencyStop) {
  can_frame f = encode(EstopCommand{true, 0}, 0x080);
  EXPECT_TRUE(decode_estop(f)->engage);
  f.data[0] = EstopCommand::kRelease ^ 0x01;  // one flipped bit must not release a stop
  EXPECT_FALSE(decode_estop(f));
}

TEST(CanFrames, IdentifiersAbove0x7FFAreExtended) {
  const can_frame f = encode(GyroFrame{}, 0x18FF0001);
  EXPECT_TRUE(f.can_id & CAN_EFF_FLAG);
  EXPECT_EQ(frame_id(f), 0x18FF0001u);
  EXPECT_EQ(frame_id(encode(GyroFrame{}, 0x7FF)), 0x7FFu);
  EXPECT_FALSE(encode(GyroFrame{}, 0x7FF).can_id & CAN_EFF_FLAG);
}

TEST(SequenceTracker, CountsGapsAcrossTheWrap) {
  SequenceTracker t;
  EXPECT_EQ(t.update(250), 0u);
  EXPECT_EQ(t.update(251), 0u);
  EXPECT_EQ(t.update(255), 3u);  // 252..254 lost
  EXPECT_EQ(t.update(0), 0u);    // wrapped in order
  EXPECT_EQ(t.update(2), 1u);    // 1 lost across nothing special
  EXPECT_EQ(t.counts().lost, 4u);
  EXPECT_EQ(t.counts().frames, 5u);
}

TEST(SequenceTracker, TellsRepeatsAndRestartsFromLoss) {
  SequenceTracker t;
  t.update(10);
  t.update(10);
  EXPECT_EQ(t.counts().repeated, 1u);
  t.update(3);  // backwards: the sender restarted
  EXPECT_EQ(t.counts().restarts, 1u);
  EXPECT_EQ(t.counts().lost, 0u);
  EXPECT_EQ(t.update(4), 0u);  // and counting resumes from there
}

TEST(WrappedDelta, UnwrapsA24BitCounterBothWays) {
  EXPECT_EQ(wrapped_delta(0xFFFFF0, 0x000010, 24), 0x20);
  EXPECT_EQ(wrapped_delta(0x000010, 0xFFFFF0, 24), -0x20);
  EXPECT_EQ(wrapped_delta(100, 100, 24), 0);
  EXPECT_EQ(wrapped_delta(0xFFFFFFFFu, 5, 32), 6);
}

}  // namespace
}  // namespace yawscan::drivers::can
