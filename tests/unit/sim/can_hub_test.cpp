// The user-space CAN bus end to end: the simulator's hub and the daemon's UserCanBus backend
// over real abstract SOCK_SEQPACKET sockets — delivery, hub timestamps, filters, error frames,
// faults and a vanishing hub; and the SocketCAN backend's verdict on this kernel.
#include <linux/can/error.h>
#include <poll.h>

#include <gtest/gtest.h>

#include <chrono>
#include <vector>

#include "yawscan/drivers/can/base_frames.hpp"
#include "yawscan/drivers/can/can_bus.hpp"
#include "yawscan/sim/can_hub.hpp"
#include "yawscan/sim/sim_clock.hpp"

namespace yawscan::sim {
namespace {

namespace can = drivers::can;
using namespace std::chrono_literals;

std::string unique_bus(const char* name) {
  return std::string("test-") + name + "-" + std::to_string(::getpid());
}

// Frames arriving within `timeout` (until `want` have come).
std::vector<can::CanRx> receive(can::CanBus& bus, std::size_t want,
                                std::chrono::milliseconds timeout = 3000ms, int* error = nullptr) {
  std::vector<can::CanRx> got;
  std::array<can::CanRx, 16> buf{};
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (got.size() < want && std::chrono::steady_clock::now() < deadline) {
    pollfd p{bus.fd(), POLLIN, 0};
    ::poll(&p, 1, 50);
    const auto r = bus.receive(buf);
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.count));
    if (r.error != 0) {
      if (error) *error = r.error;
      break;
    }
  }
  return got;
}

// Waits until the hub has counted `n` nodes (a connect is accepted on the hub's thread).
bool nodes(CanHub& hub, std::size_t n) {
  for (int i = 0; i < 300; ++i) {
    if (hub.counters().nodes >= n) return true;
    std::this_thread::sleep_for(10ms);  // polling a condition, not synchronising on time
  }
  return false;
}

bool connected(CanHub& hub, can::CanBus& /*bus*/, std::size_t n) { return nodes(hub, n); }

TEST(CanHub, DeliversDeviceFramesWithTheHubsTimestamp) {
  auto hub = CanHub::open(unique_bus("stamp"));
  ASSERT_TRUE(hub) << hub.error().message;
  (*hub)->start();
  auto bus = can::open_user_can((*hub)->bus(), {});
  ASSERT_TRUE(bus) << bus.error().message;
  ASSERT_TRUE(connected(**hub, **bus, 1));
  const core::MonoTime before = sim_now();
  (*hub)->send(can::encode(can::GyroFrame{-42, 1, can::GyroFrame::kValid}, 0x202));
  const auto got = receive(**bus, 1);
  const core::MonoTime after = sim_now();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(can::decode_gyro(got[0].frame)->yaw_rate_urad_s, -42);
  EXPECT_GE(got[0].time, before);
  EXPECT_LE(got[0].time, after);
}

TEST(CanHub, NodesHearEachOtherAndTheHubButNotThemselves) {
  auto hub = CanHub::open(unique_bus("nodes"));
  ASSERT_TRUE(hub);
  std::atomic<int> heard{0};
  (*hub)->add_listener([&](const can::CanRx& rx) {
    if (can::frame_id(rx.frame) == 0x101) heard.fetch_add(1);
  });
  (*hub)->start();
  auto a = can::open_user_can((*hub)->bus(), {});
  auto b = can::open_user_can((*hub)->bus(), {{0x101, CAN_SFF_MASK}});
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(connected(**hub, **b, 2));
  ASSERT_TRUE((*a)->send(can::encode(can::VelocityCommand{100, 0, 1, 1}, 0x101)));
  const auto got = receive(**b, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(can::decode_velocity(got[0].frame)->v_mm_s, 100);
  EXPECT_TRUE(receive(**a, 1, 200ms).empty());  // a wire does not echo to its sender
  for (int i = 0; i < 300 && heard.load() == 0; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(heard.load(), 1);
}

TEST(CanHub, FiltersMatchAsCanRawFilterDoes) {
  auto hub = CanHub::open(unique_bus("filter"));
  ASSERT_TRUE(hub);
  (*hub)->start();
  auto bus = can::open_user_can((*hub)->bus(), {{0x200, 0x7F0}});  // 0x200..0x20F
  ASSERT_TRUE(bus);
  ASSERT_TRUE(connected(**hub, **bus, 1));
  (*hub)->send(can::encode(can::GyroFrame{}, 0x181));
  (*hub)->send(can::encode(can::GyroFrame{}, 0x20F));
  (*hub)->send(can::encode(can::GyroFrame{}, 0x210));
  (*hub)->send(can::encode(can::GyroFrame{}, 0x201));
  const auto got = receive(**bus, 3, 500ms);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(can::frame_id(got[0].frame), 0x20Fu);
  EXPECT_EQ(can::frame_id(got[1].frame), 0x201u);
}

TEST(CanHub, ErrorFramesAreCountedAndBusOffReported) {
  auto hub = CanHub::open(unique_bus("errors"));
  ASSERT_TRUE(hub);
  (*hub)->start();
  auto bus = can::open_user_can((*hub)->bus(), {});
  ASSERT_TRUE(bus);
  ASSERT_TRUE(connected(**hub, **bus, 1));
  can_frame err{};
  err.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  err.len = CAN_ERR_DLC;
  (*hub)->send(err);
  (*hub)->send(can::encode(can::GyroFrame{}, 0x202));
  const auto got = receive(**bus, 1);
  ASSERT_EQ(got.size(), 1u);  // the data frame only
  EXPECT_EQ((*bus)->stats().error_frames.load(), 1u);
  EXPECT_EQ((*bus)->stats().bus_off.load(), 1u);
  EXPECT_EQ((*bus)->stats().last_error_class.load(), CAN_ERR_BUSOFF);
}

TEST(CanHub, SilenceAndLossFaultsWithholdFrames) {
  auto hub = CanHub::open(unique_bus("faults"), 3);
  ASSERT_TRUE(hub);
  (*hub)->start();
  auto bus = can::open_user_can((*hub)->bus(), {});
  ASSERT_TRUE(bus);
  ASSERT_TRUE(connected(**hub, **bus, 1));
  (*hub)->set_silent(true);
  for (int i = 0; i < 10; ++i) (*hub)->send(can::encode(can::GyroFrame{}, 0x202));
  (*hub)->set_silent(false);
  (*hub)->set_loss(0.5);
  for (int i = 0; i < 200; ++i) (*hub)->send(can::encode(can::GyroFrame{}, 0x202));
  const auto got = receive(**bus, 200, 1000ms);
  const auto c = (*hub)->counters();
  EXPECT_EQ(c.silenced, 10u);
  EXPECT_GT(c.lost, 50u);
  EXPECT_LT(c.lost, 150u);
  EXPECT_EQ(got.size(), 200u - c.lost);
}

TEST(CanHub, AVanishedHubIsAnErrorTheReceiverSees) {
  auto hub = CanHub::open(unique_bus("vanish"));
  ASSERT_TRUE(hub);
  (*hub)->start();
  auto bus = can::open_user_can((*hub)->bus(), {});
  ASSERT_TRUE(bus);
  ASSERT_TRUE(connected(**hub, **bus, 1));
  hub->reset();
  int error = 0;
  receive(**bus, 1, 3000ms, &error);
  EXPECT_NE(error, 0);
}

TEST(UserCanBus, WithoutTheSimulatorTheErrorSaysWhatToStart) {
  auto bus = can::open_user_can(unique_bus("nobody"), {});
  ASSERT_FALSE(bus);
  EXPECT_EQ(bus.error().code, core::ErrorCode::kNotFound);
  EXPECT_NE(bus.error().message.find("simulator"), std::string::npos) << bus.error().message;
}

TEST(SocketCanBus, OpensOrSaysWhyOnThisKernel) {
  auto bus = can::open_socketcan("vcan0", {{0x181, CAN_SFF_MASK}});
  if (bus) {
    EXPECT_EQ((*bus)->describe(), "socketcan vcan0");  // a kernel with vcan0 (the qemu HIL)
    return;
  }
  // No AF_CAN (this machine) or no such interface: either way the message names the fix.
  const std::string& m = bus.error().message;
  EXPECT_TRUE(m.find("can.backend: user") != std::string::npos ||
              m.find("can.interface") != std::string::npos)
      << m;
}

TEST(SocketCanBus, RefusesAnInterfaceNameTheKernelCannotHold) {
  auto bus = can::open_socketcan("a-name-far-too-long-for-ifnamsiz", {});
  ASSERT_FALSE(bus);
  EXPECT_EQ(bus.error().code, core::ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace yawscan::sim
