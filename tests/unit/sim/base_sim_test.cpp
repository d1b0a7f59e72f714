// BaseSim on a real user-space CAN hub: the scripted mode drives its route itself, counting but
// ignoring velocity commands and obeying the emergency stop; the 1 kHz truth history answers
// pose_at() by interpolation and poses_since() for trajectory files; commands mode still stops
// when the heartbeat stops.
#include "yawscan/sim/base_sim.hpp"

#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <thread>

#include "yawscan/drivers/can/base_frames.hpp"
#include "yawscan/drivers/can/can_bus.hpp"
#include "yawscan/sim/sim_clock.hpp"

namespace yawscan::sim {
namespace {

namespace can = drivers::can;
using namespace std::chrono_literals;

std::string unique_bus(const char* name) {
  return std::string("test-base-") + name + "-" + std::to_string(::getpid());
}

// Polls a condition (not synchronising on time) for up to `patience`.
bool until(const std::function<bool()>& ok, std::chrono::milliseconds patience = 15s) {
  const auto deadline = std::chrono::steady_clock::now() + patience;
  while (std::chrono::steady_clock::now() < deadline) {
    if (ok()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return ok();
}

struct Rig {
  std::unique_ptr<CanHub> hub;
  std::unique_ptr<BaseSim> base;
  std::unique_ptr<can::CanBus> node;  // the daemon's side of the bus
  explicit Rig(const char* name, BaseSimConfig config) {
    auto h = CanHub::open(unique_bus(name));
    EXPECT_TRUE(h) << h.error().message;
    hub = std::move(*h);
    base = std::make_unique<BaseSim>(std::move(config), *hub);
    hub->start();
    auto n = can::open_user_can(hub->bus(), {});
    EXPECT_TRUE(n) << n.error().message;
    node = std::move(*n);
    EXPECT_TRUE(until([&] { return hub->counters().nodes >= 1; }));
    base->start();
  }
  ~Rig() {
    base->stop();
    hub->stop();
  }
  void command(double v, double w) {
    (void)node->send(can::encode(
        can::VelocityCommand{static_cast<std::int16_t>(v * 1000),
                             static_cast<std::int16_t>(w * 1000), 0, can::VelocityCommand::kDrive},
        0x101));
  }
  void estop(bool engage) { (void)node->send(can::encode(can::EstopCommand{engage, 0}, 0x080)); }
};

BaseSimConfig scripted(std::vector<world::RouteWaypoint> waypoints) {
  BaseSimConfig c;
  c.mode = BaseMode::kScripted;
  c.route.waypoints = std::move(waypoints);
  c.route.speed_m_s = 0.5;
  c.route.turn_rad_s = 1.0;
  return c;
}

TEST(BaseSim, ScriptedModeDrivesItsRouteAndCountsButIgnoresCommands) {
  Rig rig("scripted", scripted({{{0.6, 0.0}, 0.0}}));
  std::atomic<bool> sending{true};
  std::thread daemon([&] {
    while (sending.load()) {
      rig.command(-0.5, 1.0);  // backwards and turning: must be ignored
      std::this_thread::sleep_for(20ms);
    }
  });
  EXPECT_TRUE(until([&] { return rig.base->counters().route_done; }));
  sending = false;
  daemon.join();
  const BasePose p = rig.base->pose();
  EXPECT_NEAR(p.x_m, 0.6, 0.05);
  EXPECT_NEAR(p.y_m, 0.0, 0.02);
  const BaseSim::Counters c = rig.base->counters();
  EXPECT_GT(c.commands, 5u);
  EXPECT_EQ(c.waypoints_reached, 1u);
  EXPECT_GT(c.ticks, 1000u);
}

TEST(BaseSim, ScriptedModeStopsOnAnEmergencyStopAndGoesOnWhenReleased) {
  Rig rig("estop", scripted({{{20.0, 0.0}, 0.0}}));
  ASSERT_TRUE(until([&] { return rig.base->pose().x_m > 0.3; }));
  rig.estop(true);
  ASSERT_TRUE(until([&] { return rig.base->counters().estop_latched; }));
  ASSERT_TRUE(until([&] { return std::abs(rig.base->pose().v_m_s) < 1e-9; }));
  const double held = rig.base->pose().x_m;
  const std::uint64_t ticks = rig.base->counters().ticks;
  ASSERT_TRUE(until([&] { return rig.base->counters().ticks > ticks + 200; }));
  EXPECT_EQ(rig.base->pose().x_m, held);
  rig.estop(false);
  EXPECT_TRUE(until([&] { return rig.base->pose().x_m > held + 0.1; }));
  EXPECT_EQ(rig.base->counters().estops, 1u);
}

TEST(BaseSim, PoseAtInterpolatesTheOneKilohertzTruthHistory) {
  BaseSimConfig c = scripted({{{20.0, 0.0}, 0.0}});
  c.history_s = 0.5;
  Rig rig("history", c);
  ASSERT_TRUE(until([&] { return rig.base->pose().x_m > 0.3; }));
  const std::vector<TimedBasePose> all = rig.base->poses_since(core::MonoTime{}, 0ns);
  ASSERT_GT(all.size(), 400u);
  EXPECT_LE(all.size(), 502u);  // the last 0.5 s only
  std::size_t one_ms = 0;
  for (std::size_t i = 1; i < all.size(); ++i) one_ms += all[i].time - all[i - 1].time == 1ms;
  EXPECT_GE(one_ms, all.size() - 3);  // a fixed tick (a long catch-up tick at most rarely)

  const TimedBasePose& a = all[all.size() / 2];
  const TimedBasePose& b = all[all.size() / 2 + 1];
  ASSERT_GT(b.pose.x_m, a.pose.x_m);
  const std::optional<BasePose> exact = rig.base->pose_at(a.time);
  ASSERT_TRUE(exact);
  EXPECT_EQ(exact->x_m, a.pose.x_m);
  const core::MonoTime quarter = a.time + (b.time - a.time) / 4;
  const std::optional<BasePose> q = rig.base->pose_at(quarter);
  ASSERT_TRUE(q);
  const double f = core::to_seconds(quarter - a.time) / core::to_seconds(b.time - a.time);
  EXPECT_NEAR(q->x_m, a.pose.x_m + f * (b.pose.x_m - a.pose.x_m), 1e-12);
  EXPECT_NEAR(q->yaw_rad, a.pose.yaw_rad + f * (b.pose.yaw_rad - a.pose.yaw_rad), 1e-12);
  EXPECT_FALSE(rig.base->pose_at(all.front().time - 1ms));
  EXPECT_FALSE(rig.base->pose_at(sim_now() + 1s));

  // Thinned for trajectory.csv: 100 Hz, continuing where the previous call ended.
  const std::vector<TimedBasePose> thin = rig.base->poses_since(all.front().time, 10ms);
  ASSERT_GT(thin.size(), 30u);
  for (std::size_t i = 1; i < thin.size(); ++i) EXPECT_GE(thin[i].time - thin[i - 1].time, 10ms);
  EXPECT_GT(thin.front().time, all.front().time);
  const std::vector<TimedBasePose> next = rig.base->poses_since(thin.back().time, 10ms);
  if (!next.empty()) {
    EXPECT_GT(next.front().time, thin.back().time);
  }
}

TEST(BaseSim, CommandsModeFollowsCommandsAndStopsWhenTheHeartbeatStops) {
  Rig rig("commands", BaseSimConfig{});
  std::atomic<bool> sending{true};
  std::thread daemon([&] {
    while (sending.load()) {
      rig.command(0.4, 0.0);
      std::this_thread::sleep_for(20ms);
    }
  });
  EXPECT_TRUE(until([&] { return rig.base->pose().x_m > 0.2; }));
  sending = false;
  daemon.join();
  EXPECT_TRUE(until([&] { return rig.base->counters().command_timeouts >= 1; }));
  EXPECT_TRUE(until([&] { return std::abs(rig.base->pose().v_m_s) < 1e-9; }));
  // The wheels count the scale errors: the left more, the right less than the truth.
  const BaseModel::Odometry o = rig.base->odometry();
  EXPECT_GT(o.left_m, rig.base->pose().left_m);
  EXPECT_LT(o.right_m, rig.base->pose().right_m);
  EXPECT_NE(rig.base->odometry_errors_csv().find(",sample,"), std::string::npos);
}

}  // namespace
}  // namespace yawscan::sim
