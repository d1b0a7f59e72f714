#include "yawscan/daemon/rt/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace yawscan::daemon {
namespace {

TEST(SpscRing, PopsInPushOrder) {
  SpscRing<int> ring(4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.try_push(i));
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(ring.try_pop(v));
}

TEST(SpscRing, FullRingRefusesTheNewestAndCountsIt) {
  SpscRing<int> ring(3);  // not a power of two: the capacity is exact anyway
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(ring.try_push(i));
  EXPECT_FALSE(ring.try_push(99));
  EXPECT_FALSE(ring.try_push(100));
  const RingCounters c = ring.counters();
  EXPECT_EQ(c.pushed, 3u);
  EXPECT_EQ(c.dropped, 2u);
  EXPECT_EQ(c.size, 3u);
  EXPECT_EQ(c.capacity, 3u);
  int v = -1;
  ASSERT_TRUE(ring.try_pop(v));
  EXPECT_EQ(v, 0);  // the oldest stayed
}

TEST(SpscRing, WaitPopTimesOutWhenEmpty) {
  SpscRing<int> ring(2);
  int v = 0;
  EXPECT_FALSE(ring.wait_pop_for(v, std::chrono::milliseconds(5)));
}

TEST(SpscRing, WaitPopWakesOnPush) {
  SpscRing<int> ring(2);
  std::thread producer([&] { ring.try_push(7); });
  int v = 0;
  EXPECT_TRUE(ring.wait_pop_for(v, std::chrono::seconds(30)));
  EXPECT_EQ(v, 7);
  producer.join();
}

TEST(SpscRing, TwoThreadsKeepOrderAndLoseNothingCounted) {
  constexpr int kItems = 200000;
  SpscRing<int> ring(64);
  std::thread producer([&] {
    for (int i = 0; i < kItems;) {
      if (ring.try_push(i)) ++i;
    }
  });
  int expected = 0;
  int v = 0;
  while (expected < kItems) {
    if (ring.wait_pop_for(v, std::chrono::seconds(30))) {
      ASSERT_EQ(v, expected);
      ++expected;
    }
  }
  producer.join();
  const RingCounters c = ring.counters();
  EXPECT_EQ(c.popped, static_cast<std::uint64_t>(kItems));
  EXPECT_EQ(c.pushed, static_cast<std::uint64_t>(kItems));
}

}  // namespace
}  // namespace yawscan::daemon
