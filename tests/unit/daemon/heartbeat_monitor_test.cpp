#include "yawscan/daemon/heartbeat_monitor.hpp"

#include <gtest/gtest.h>

namespace yawscan::daemon {
namespace {

using std::chrono::milliseconds;

core::MonoTime at_ms(int ms) { return core::MonoTime{milliseconds(ms)}; }

TEST(HeartbeatMonitor, AdvancingHeartbeatsAreAlive) {
  HeartbeatMonitor m(milliseconds(500));
  std::vector<std::uint64_t> beats{1, 1};
  EXPECT_TRUE(m.check(at_ms(0), beats).all_alive);
  for (int t = 100; t <= 2000; t += 100) {
    for (auto& b : beats) ++b;
    EXPECT_TRUE(m.check(at_ms(t), beats).all_alive) << t;
  }
}

TEST(HeartbeatMonitor, SilentThreadStallsOnlyAfterTheTimeout) {
  HeartbeatMonitor m(milliseconds(500));
  std::vector<std::uint64_t> beats{1, 1};
  m.check(at_ms(0), beats);
  beats[0] = 2;
  EXPECT_TRUE(m.check(at_ms(400), beats).all_alive);  // thread 1 silent 400 ms: still fine
  beats[0] = 3;
  const auto v = m.check(at_ms(600), beats);
  EXPECT_FALSE(v.all_alive);
  EXPECT_EQ(v.stalled, std::vector<std::size_t>{1});
  EXPECT_EQ(v.newly_stalled, std::vector<std::size_t>{1});
  beats[0] = 4;
  const auto again = m.check(at_ms(700), beats);
  EXPECT_EQ(again.stalled, std::vector<std::size_t>{1});
  EXPECT_TRUE(again.newly_stalled.empty());  // reported once
}

TEST(HeartbeatMonitor, RecoveryIsReported) {
  HeartbeatMonitor m(milliseconds(100));
  std::vector<std::uint64_t> beats{5};
  m.check(at_ms(0), beats);
  EXPECT_FALSE(m.check(at_ms(200), beats).all_alive);
  beats[0] = 6;
  const auto v = m.check(at_ms(300), beats);
  EXPECT_TRUE(v.all_alive);
  EXPECT_EQ(v.recovered, std::vector<std::size_t>{0});
}

TEST(HeartbeatMonitor, ANewThreadSetStartsFresh) {
  HeartbeatMonitor m(milliseconds(100));
  std::vector<std::uint64_t> beats{5};
  m.check(at_ms(0), beats);
  std::vector<std::uint64_t> more{5, 0};
  EXPECT_TRUE(m.check(at_ms(1000), more).all_alive);  // resized: no stale verdicts
  EXPECT_FALSE(m.check(at_ms(1200), more).all_alive);
}

TEST(HeartbeatMonitor, NoThreadsIsAlive) {
  HeartbeatMonitor m(milliseconds(100));
  EXPECT_TRUE(m.check(at_ms(0), {}).all_alive);
  EXPECT_TRUE(m.check(at_ms(5000), {}).all_alive);
}

}  // namespace
}  // namespace yawscan::daemon
