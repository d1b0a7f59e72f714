// TimedRing, PoseBuffer and interpolate(): where the base was at a time — SLERP between poses,
// exact hits, the ring's wrap, too old / too new with the gap, constant-velocity extrapolation.
#include "yawscan/core/pose_buffer.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace yawscan::core {
namespace {

MonoTime ms(std::int64_t v) { return mono_from_ns(v * 1'000'000); }

StampedPose pose(MonoTime t, const Eigen::Quaterniond& q, const Eigen::Vector3d& p) {
  StampedPose s;
  s.time = t;
  s.rotation = q;
  s.translation = p;
  return s;
}

Eigen::Quaterniond rot(double angle, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
}

void expect_pose(const StampedPose& got, const StampedPose& want, double tol = 1e-12) {
  EXPECT_EQ(got.time, want.time);
  EXPECT_LT((got.translation - want.translation).norm(), tol)
      << got.translation.transpose() << " vs " << want.translation.transpose();
  EXPECT_LT(got.rotation.angularDistance(want.rotation), tol);
  EXPECT_NEAR(got.rotation.norm(), 1.0, 1e-12);
}

// A base moving at constant velocity: translation linear in time, rotation at a constant rate
// about a fixed (tilted) body axis. Both interpolation and extrapolation are exact for it.
StampedPose steady(MonoTime t) {
  const double s = to_seconds(t - ms(0));
  const Eigen::Vector3d axis = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  return pose(t, rot(0.3, {1, 0, 0}) * rot(0.5 * s, axis),
              Eigen::Vector3d(1.0, -2.0, 0.5) + s * Eigen::Vector3d(0.5, 0.2, -0.05));
}

TEST(TimedRing, BracketFindsTheSamplesAroundATimeAfterTheRingWrapped) {
  struct Sample {
    MonoTime time;
  };
  TimedRing<Sample> ring(4);
  for (int i = 0; i < 7; ++i) EXPECT_TRUE(ring.add({ms(10 * i)}));  // keeps 30, 40, 50, 60
  ASSERT_EQ(ring.size(), 4u);
  EXPECT_EQ(ring.oldest().time, ms(30));
  EXPECT_EQ(ring.newest().time, ms(60));
  EXPECT_EQ(ring.bracket(ms(30)), 0u);
  EXPECT_EQ(ring.bracket(ms(39)), 0u);
  EXPECT_EQ(ring.bracket(ms(40)), 1u);
  EXPECT_EQ(ring.bracket(ms(59)), 2u);
  EXPECT_FALSE(ring.add({ms(60)}));
  ring.clear();
  EXPECT_TRUE(ring.empty());
  EXPECT_TRUE(ring.add({ms(5)}));  // after clear() any time is new
}

TEST(TimedRing, CapacityBelowTwoIsRaisedToTwo) {
  struct Sample {
    MonoTime time;
  };
  TimedRing<Sample> ring(0);
  for (int i = 0; i < 3; ++i) ring.add({ms(i)});
  EXPECT_EQ(ring.size(), 2u);
  EXPECT_EQ(ring.oldest().time, ms(1));
}

TEST(Interpolate, TranslationLinearAndRotationBySlerpAtKnownFractions) {
  const Eigen::Vector3d axis(1.0, 2.0, 3.0);
  const Eigen::Quaterniond q0 = rot(0.2, {0, 0, 1});
  const StampedPose a = pose(ms(100), q0, {1.0, 2.0, 3.0});
  const StampedPose b = pose(ms(200), q0 * rot(0.8, axis), {2.0, 0.0, 3.5});
  for (const double f : {0.0, 0.25, 0.5, 0.9, 1.0}) {
    const MonoTime t = ms(100) + Nanos{static_cast<std::int64_t>(f * 1e8)};
    expect_pose(interpolate(a, b, t),
                pose(t, q0 * rot(0.8 * f, axis),
                     Eigen::Vector3d(1.0, 2.0, 3.0) + f * Eigen::Vector3d(1.0, -2.0, 0.5)));
  }
}

TEST(Interpolate, TakesTheShortWayWhenTheQuaternionSignsDiffer) {
  // -q is the same rotation as q: between Rz(0.1) and Rz(0.3) lies Rz(0.2), not a long way round,
  // and so does the extrapolation to Rz(0.5).
  const StampedPose a = pose(ms(0), rot(0.1, {0, 0, 1}), {0, 0, 0});
  StampedPose b = pose(ms(10), rot(0.3, {0, 0, 1}), {0, 0, 0});
  b.rotation.coeffs() = -b.rotation.coeffs();
  EXPECT_LT(interpolate(a, b, ms(5)).rotation.angularDistance(rot(0.2, {0, 0, 1})), 1e-12);
  EXPECT_LT(interpolate(a, b, ms(20)).rotation.angularDistance(rot(0.5, {0, 0, 1})), 1e-12);
  EXPECT_LT(interpolate(a, b, ms(-10)).rotation.angularDistance(rot(-0.1, {0, 0, 1})), 1e-12);
}

TEST(Interpolate, ExtrapolatesBeyondBothEndsAtConstantVelocity) {
  const StampedPose a = steady(ms(1000)), b = steady(ms(1010));
  for (const std::int64_t t : {970, 1015, 1040, 1100})
    expect_pose(interpolate(a, b, ms(t)), steady(ms(t)), 1e-12);
}

TEST(PoseBuffer, EmptyHasNoPose) {
  const PoseBuffer buffer;
  const PoseAt p = buffer.at(ms(5));
  EXPECT_EQ(p.status, PoseLookup::kEmpty);
  EXPECT_FALSE(p.ok());
  EXPECT_TRUE(buffer.empty());
}

TEST(PoseBuffer, InterpolatesBetweenTheTwoPosesAroundTheTime) {
  PoseBuffer buffer;
  // Poses of a steady motion at 100 Hz: any time between them is exact.
  for (int i = 0; i <= 20; ++i) ASSERT_TRUE(buffer.add(steady(ms(1000 + 10 * i))));
  for (const std::int64_t t_ns :
       {1'000'000'001LL, 1'003'333'333LL, 1'099'999'999LL, 1'150'000'000LL}) {
    const PoseAt p = buffer.at(mono_from_ns(t_ns));
    ASSERT_EQ(p.status, PoseLookup::kInterpolated) << t_ns;
    EXPECT_TRUE(p.ok());
    EXPECT_EQ(p.gap, Nanos{0});
    expect_pose(p.pose, steady(mono_from_ns(t_ns)), 1e-12);
  }
}

TEST(PoseBuffer, ExactHitsReturnTheStoredPoseIncludingOldestAndNewest) {
  PoseBuffer buffer;
  for (int i = 0; i <= 5; ++i) {
    buffer.add(pose(ms(10 * i), rot(0.1 * i * i, {0, 1, 1}), {1.0 * i, -0.5 * i * i, 0.0}));
  }
  for (int i = 0; i <= 5; ++i) {
    const PoseAt p = buffer.at(ms(10 * i));
    ASSERT_EQ(p.status, PoseLookup::kInterpolated) << i;
    EXPECT_EQ(p.gap, Nanos{0});
    expect_pose(p.pose,
                pose(ms(10 * i), rot(0.1 * i * i, {0, 1, 1}), {1.0 * i, -0.5 * i * i, 0.0}));
  }
}

TEST(PoseBuffer, RefusesPosesNotNewerThanTheNewest) {
  PoseBuffer buffer;
  EXPECT_TRUE(buffer.add(pose(ms(10), rot(0, {0, 0, 1}), {0, 0, 0})));
  EXPECT_TRUE(buffer.add(pose(ms(20), rot(0, {0, 0, 1}), {1, 0, 0})));
  EXPECT_FALSE(buffer.add(pose(ms(20), rot(0, {0, 0, 1}), {9, 9, 9})));  // same time
  EXPECT_FALSE(buffer.add(pose(ms(15), rot(0, {0, 0, 1}), {9, 9, 9})));  // older
  EXPECT_EQ(buffer.size(), 2u);
  EXPECT_EQ(buffer.newest(), ms(20));
  EXPECT_LT((buffer.at(ms(15)).pose.translation - Eigen::Vector3d(0.5, 0, 0)).norm(), 1e-15);
  EXPECT_LT((buffer.at(ms(20)).pose.translation - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);
}

TEST(PoseBuffer, RingWrapKeepsTheNewestCapacityPoses) {
  PoseBufferConfig config;
  config.capacity = 8;
  PoseBuffer buffer(config);
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(buffer.add(steady(ms(10 * i))));
  EXPECT_EQ(buffer.size(), 8u);
  EXPECT_EQ(buffer.oldest(), ms(120));
  EXPECT_EQ(buffer.newest(), ms(190));
  const PoseAt before = buffer.at(ms(115));
  EXPECT_EQ(before.status, PoseLookup::kTooOld);
  EXPECT_EQ(before.gap, Nanos{5'000'000});
  for (const std::int64_t t : {120, 125, 150, 183, 190}) {
    const PoseAt p = buffer.at(ms(t));
    ASSERT_EQ(p.status, PoseLookup::kInterpolated) << t;
    expect_pose(p.pose, steady(ms(t)), 1e-12);
  }
}

TEST(PoseBuffer, TooOldAndTooNewReportTheGap) {
  PoseBufferConfig config;
  config.max_extrapolation = Nanos{50'000'000};
  PoseBuffer buffer(config);
  buffer.add(steady(ms(1000)));
  buffer.add(steady(ms(1010)));
  const PoseAt old = buffer.at(ms(1000) - Nanos{1});
  EXPECT_EQ(old.status, PoseLookup::kTooOld);
  EXPECT_FALSE(old.ok());
  EXPECT_EQ(old.gap, Nanos{1});
  const PoseAt late = buffer.at(ms(1060) + Nanos{1});
  EXPECT_EQ(late.status, PoseLookup::kTooNew);
  EXPECT_FALSE(late.ok());
  EXPECT_EQ(late.gap, Nanos{50'000'001});
  EXPECT_EQ(buffer.at(ms(1200)).gap, Nanos{190'000'000});
}

TEST(PoseBuffer, ExtrapolatesAtConstantVelocityUpToTheBound) {
  PoseBufferConfig config;
  config.max_extrapolation = Nanos{50'000'000};
  PoseBuffer buffer(config);
  for (int i = 0; i <= 10; ++i) buffer.add(steady(ms(1000 + 10 * i)));  // newest: 1100 ms
  for (const std::int64_t dt : {1, 20, 50}) {
    const PoseAt p = buffer.at(ms(1100 + dt));
    ASSERT_EQ(p.status, PoseLookup::kExtrapolated) << dt;
    EXPECT_TRUE(p.ok());
    EXPECT_EQ(p.gap, Nanos{dt * 1'000'000});
    expect_pose(p.pose, steady(ms(1100 + dt)), 1e-12);  // rotation included
  }
  // Rotating noticeably: 0.5 rad/s over 50 ms is 1.4 deg, so a held pose would be off by that.
  EXPECT_GT(buffer.at(ms(1150)).pose.rotation.angularDistance(steady(ms(1100)).rotation), 0.02);
}

TEST(PoseBuffer, OnePoseIsHeldWithinTheBound) {
  PoseBuffer buffer;
  const StampedPose only = pose(ms(10), rot(0.4, {0, 0, 1}), {1, 2, 3});
  buffer.add(only);
  const PoseAt p = buffer.at(ms(30));
  EXPECT_EQ(p.status, PoseLookup::kExtrapolated);
  EXPECT_EQ(p.gap, Nanos{20'000'000});
  expect_pose(p.pose, pose(ms(30), only.rotation, only.translation));
  EXPECT_EQ(buffer.at(ms(10)).status, PoseLookup::kInterpolated);
  EXPECT_EQ(buffer.at(ms(9)).status, PoseLookup::kTooOld);
}

TEST(PoseBuffer, ClearForgetsEveryPose) {
  PoseBuffer buffer;
  buffer.add(steady(ms(10)));
  buffer.add(steady(ms(20)));
  buffer.clear();
  EXPECT_EQ(buffer.at(ms(15)).status, PoseLookup::kEmpty);
  EXPECT_TRUE(buffer.add(steady(ms(5))));
}

}  // namespace
}  // namespace yawscan::core
