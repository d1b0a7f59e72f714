// The SocketCAN backend of CanBus on a real kernel: vcan0 inside the kernel-HIL VM
// (tests/kernel/run.sh), or YAWSCAN_CAN_INTERFACE. Filters, kernel receive timestamps mapped to
// CLOCK_MONOTONIC, the kernel's drop counter, error frames and bus-off, and a vanished interface.
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

#include <gtest/gtest.h>

#include "kernel_env.hpp"
#include "yawscan/drivers/can/can_bus.hpp"
#include "yawscan/drivers/clock.hpp"
#include "yawscan/drivers/unique_fd.hpp"

namespace yawscan::test {
namespace {

using namespace std::chrono_literals;
using drivers::can::CanBus;
using drivers::can::CanFilter;
using drivers::can::CanRx;

// A second, plain raw socket on the interface: the other node on the wire.
class Peer {
 public:
  explicit Peer(const std::string& interface) {
    fd_ = drivers::UniqueFd(::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW));
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, interface.c_str(), IFNAMSIZ - 1);
    ok_ = fd_.valid() && ::ioctl(fd_.get(), SIOCGIFINDEX, &ifr) == 0;
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    ok_ = ok_ && ::bind(fd_.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  }
  bool ok() const { return ok_; }
  // Sends, retrying while the interface's queue is full; false on any other error.
  bool send(canid_t id, std::uint8_t first_byte = 0) {
    can_frame f{};
    f.can_id = id;
    f.len = 2;
    f.data[0] = first_byte;
    for (int attempt = 0; attempt < 1000; ++attempt) {
      if (::write(fd_.get(), &f, sizeof f) == static_cast<ssize_t>(sizeof f)) return true;
      if (errno != ENOBUFS && errno != EAGAIN) return false;
      std::this_thread::sleep_for(1ms);
    }
    return false;
  }
  int last_errno() const { return errno; }

 private:
  drivers::UniqueFd fd_;
  bool ok_ = false;
};

// Receives until `want` frames arrived or `patience` passed.
std::vector<CanRx> receive(CanBus& bus, std::size_t want,
                           std::chrono::milliseconds patience = 10s) {
  std::vector<CanRx> got;
  std::array<CanRx, 64> batch{};
  const auto deadline = std::chrono::steady_clock::now() + patience;
  while (got.size() < want && std::chrono::steady_clock::now() < deadline) {
    const auto r = bus.receive(batch);
    EXPECT_EQ(r.error, 0) << std::strerror(r.error);
    got.insert(got.end(), batch.begin(), batch.begin() + static_cast<std::ptrdiff_t>(r.count));
    if (r.count == 0) std::this_thread::sleep_for(1ms);
  }
  return got;
}

class SocketCan : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!kernel_hil()) GTEST_SKIP() << kNotInVm;
  }
};

TEST_F(SocketCan, FiltersPassOnlyTheRequestedIdsWithMonotonicKernelStamps) {
  auto bus = drivers::can::open_socketcan(
      can_interface(),
      {CanFilter{0x181, 0x7FF}, CanFilter{0x200, 0x700}, CanFilter{0x1ABCDE, 0x1FFFFFFF}});
  ASSERT_TRUE(bus) << bus.error().message;
  EXPECT_EQ((*bus)->describe(), "socketcan " + can_interface());
  Peer peer(can_interface());
  ASSERT_TRUE(peer.ok());
  const core::MonoTime before = drivers::mono_now();
  for (canid_t id : {0x180u, 0x181u, 0x182u, 0x2FFu, 0x3FFu, 0x1ABCDEu | CAN_EFF_FLAG,
                     0x1ABCDFu | CAN_EFF_FLAG}) {
    ASSERT_TRUE(peer.send(id)) << std::strerror(peer.last_errno());
  }
  const auto got = receive(**bus, 3);
  const core::MonoTime after = drivers::mono_now();
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(drivers::can::frame_id(got[0].frame), 0x181u);
  EXPECT_EQ(drivers::can::frame_id(got[1].frame), 0x2FFu);
  EXPECT_EQ(drivers::can::frame_id(got[2].frame), 0x1ABCDEu);
  EXPECT_TRUE(receive(**bus, 1, 300ms).empty());  // nothing else came through (vcan is synchronous)
  for (const CanRx& rx : got) {
    // The kernel's CLOCK_REALTIME stamp, moved onto CLOCK_MONOTONIC.
    EXPECT_GE(rx.time, before);
    EXPECT_LE(rx.time, after);
  }
  EXPECT_LE(got[0].time, got[1].time);
  EXPECT_LE(got[1].time, got[2].time);
  EXPECT_EQ((*bus)->stats().received.load(), 3u);
}

TEST_F(SocketCan, SendsFramesTheOtherNodeReceives) {
  auto bus = drivers::can::open_socketcan(can_interface(), {});
  ASSERT_TRUE(bus) << bus.error().message;
  auto listener = drivers::can::open_socketcan(can_interface(), {CanFilter{0x601, 0x7FF}});
  ASSERT_TRUE(listener) << listener.error().message;
  can_frame f{};
  f.can_id = 0x601;
  f.len = 8;
  for (std::uint8_t i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  ASSERT_TRUE((*bus)->send(f));
  const auto got = receive(**listener, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(std::memcmp(got[0].frame.data, f.data, 8), 0);
  EXPECT_EQ((*bus)->stats().sent.load(), 1u);
}

TEST_F(SocketCan, TheKernelsDropCounterReachesTheStats) {
  // Nobody reads while 4000 frames arrive: the socket's receive queue overflows. The kernel
  // stamps each queued frame with the socket's drop count at that moment (SO_RXQ_OVFL), so the
  // count shows with the first frame queued after the drops: one more frame, once drained.
  auto bus = drivers::can::open_socketcan(can_interface(), {CanFilter{0x300, 0x7FF}});
  ASSERT_TRUE(bus) << bus.error().message;
  Peer peer(can_interface());
  constexpr int kSent = 4000;
  for (int i = 0; i < kSent; ++i) {
    ASSERT_TRUE(peer.send(0x300, static_cast<std::uint8_t>(i))) << std::strerror(peer.last_errno());
  }
  auto drain = [&] {
    std::size_t n = 0;
    std::array<CanRx, 64> batch{};
    for (std::size_t got = 1; got > 0; n += got) got = (*bus)->receive(batch).count;
    return n;
  };
  const std::size_t queued = drain();
  EXPECT_EQ((*bus)->stats().overflow_drops.load(), 0u);  // those were queued before any drop
  ASSERT_TRUE(peer.send(0x300, 0xFF));
  ASSERT_EQ(receive(**bus, 1).size(), 1u);
  const std::uint64_t dropped = (*bus)->stats().overflow_drops.load();
  std::printf("queued %zu of %d, the kernel dropped %llu\n", queued, kSent,
              static_cast<unsigned long long>(dropped));
  EXPECT_GT(dropped, 0u);
  EXPECT_EQ(queued + dropped, static_cast<std::size_t>(kSent));
  EXPECT_EQ((*bus)->stats().received.load(), queued + 1);
}

TEST_F(SocketCan, ErrorFramesAreCountedNotReturnedAndBusOffIsSeen) {
  auto bus = drivers::can::open_socketcan(can_interface(), {CanFilter{0x181, 0x7FF}});
  ASSERT_TRUE(bus) << bus.error().message;
  Peer peer(can_interface());
  // vcan has no controller to raise errors; a raw socket may put error frames on it, which
  // reach every socket whose error mask asks for them, as a controller's would.
  if (!peer.send(CAN_ERR_FLAG | CAN_ERR_CRTL)) {
    GTEST_SKIP() << "this kernel refuses error frames on vcan: "
                 << std::strerror(peer.last_errno());
  }
  ASSERT_TRUE(peer.send(CAN_ERR_FLAG | CAN_ERR_BUSOFF));
  ASSERT_TRUE(peer.send(0x181));
  const auto got = receive(**bus, 1);
  ASSERT_EQ(got.size(), 1u);  // only the data frame is returned
  EXPECT_EQ(drivers::can::frame_id(got[0].frame), 0x181u);
  EXPECT_EQ((*bus)->stats().error_frames.load(), 2u);
  EXPECT_EQ((*bus)->stats().bus_off.load(), 1u);
  EXPECT_EQ((*bus)->stats().last_error_class.load(), static_cast<std::uint32_t>(CAN_ERR_BUSOFF));
}

TEST_F(SocketCan, AMissingInterfaceIsNamedAndAVanishedOneAsksForAReopen) {
  auto missing = drivers::can::open_socketcan("vcan9", {});
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("vcan9"), std::string::npos) << missing.error().message;
  EXPECT_NE(missing.error().message.find("ip link"), std::string::npos) << missing.error().message;

  ASSERT_EQ(run_shell("ip link add dev vcan1 type vcan && ip link set vcan1 up"), 0);
  auto bus = drivers::can::open_socketcan("vcan1", {});
  ASSERT_TRUE(bus) << bus.error().message;
  ASSERT_EQ(run_shell("ip link delete vcan1"), 0);
  std::array<CanRx, 8> batch{};
  int error = 0;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (error == 0 && std::chrono::steady_clock::now() < deadline) {
    error = (*bus)->receive(batch).error;
    if (error == 0) std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(error, ENODEV) << std::strerror(error);
}

}  // namespace
}  // namespace yawscan::test
