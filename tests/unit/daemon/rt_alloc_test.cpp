// Proves the real-time hand-offs allocate nothing once constructed: this binary replaces the
// global operator new/delete with counting versions.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <numbers>
#include <thread>

#include "yawscan/daemon/assembler.hpp"
#include "yawscan/daemon/can_link.hpp"
#include "yawscan/daemon/rt/clock.hpp"
#include "yawscan/daemon/rt/periodic_loop.hpp"
#include "yawscan/daemon/rt/rt_log.hpp"
#include "yawscan/daemon/rt/spsc_ring.hpp"
#include "yawscan/daemon/session_recorder.hpp"
#include "yawscan/drivers/can/base_frames.hpp"
#include "yawscan/drivers/can/scan_drive_frames.hpp"
#include "yawscan/drivers/can/user_can_wire.hpp"
#include "yawscan/drivers/local_socket.hpp"

namespace {
std::atomic<long> g_allocations{0};
thread_local long t_allocations = 0;  // this thread's: other threads (sessions) may allocate
int* volatile g_escape = nullptr;     // keeps the optimiser from eliding the probe allocation
}  // namespace

// The replacements pair malloc with free; g++ cannot see that and warns about the pairing.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  ++t_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  ++t_allocations;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace yawscan::daemon {
namespace {

struct Sample {
  std::int64_t t;
  double values[6];
};

// Counts allocations made by `f`.
template <class F>
long allocations_in(F&& f) {
  const long before = g_allocations.load();
  f();
  return g_allocations.load() - before;
}

// Counts allocations made by `f` on the calling thread only.
template <class F>
long allocations_on_this_thread_in(F&& f) {
  const long before = t_allocations;
  f();
  return t_allocations - before;
}

TEST(RtAllocation, CountingOperatorNewSeesAllocations) {
  // Guards against a counter that cannot fail.
  EXPECT_GE(allocations_in([] {
              g_escape = new int(3);
              delete g_escape;
            }),
            1);
}

TEST(RtAllocation, RingHandOffAllocatesNothing) {
  SpscRing<Sample> ring(128);
  Sample out{};
  const long n = allocations_in([&] {
    for (int round = 0; round < 1000; ++round) {
      for (int i = 0; i < 100; ++i) ring.try_push(Sample{i, {}});
      while (ring.try_pop(out)) {
      }
    }
    for (int i = 0; i < 200; ++i) ring.try_push(Sample{i, {}});  // includes refusals when full
  });
  EXPECT_EQ(n, 0);
  EXPECT_GT(ring.counters().dropped, 0u);
}

TEST(RtAllocation, RtLogAllocatesNothing) {
  RtLog log(64);
  const long n = allocations_in([&] {
    for (int i = 0; i < 500; ++i) {
      log.log(core::mono_from_ns(i), config::LogLevel::kWarn, "cycle {} took {} us on {}", i, 1.5,
              "cpu0");
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(log.ring().counters().pushed, 64u);
}

TEST(RtAllocation, PeriodicLoopAllocatesNothing) {
  PeriodicLoop loop(std::chrono::microseconds(200));
  std::atomic<bool> stop{false};
  int cycles = 0;
  const long n = allocations_in([&] {
    loop.run(stop, [&](core::MonoTime) {
      if (++cycles == 20) stop.store(true);
    });
  });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(cycles, 20);
}

TEST(RtAllocation, CanRxStepAndAssemblerStepAllocateNothing) {
  namespace can = drivers::can;
  const std::string bus = "alloc-" + std::to_string(::getpid());
  auto hub = drivers::LocalHub::open(can::user_can_address(bus));
  ASSERT_TRUE(hub) << hub.error().message;
  config::YawscanConfig c;
  c.can.backend = config::CanBackend::kUser;
  c.can.interface = bus;
  CanLink link(c.can, c.scan_drive, c.base);
  Assembler assembler(c, inputs_of(nullptr, &link, nullptr), AssemblerOutputs{});
  link.start();
  for (int i = 0; i < 500 && hub->peers() == 0; ++i)
    hub->poll_once(std::chrono::milliseconds(10), {});
  ASSERT_EQ(hub->peers(), 1u);
  for (int i = 0; i < 500 && link.status()["state"] != "open"; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // polling a condition
  }
  ASSERT_EQ(link.status()["state"], "open");
  RtLog log(256);
  // Every kind, a malformed frame, an unknown id, sequence gaps, a wheel-counter wrap.
  auto send = [&](const can_frame& f) { hub->broadcast(can::pack_user_can(f, mono_now())); };
  // Sent in bursts that fit a node's socket queue (~270 messages), each read by a few cycles.
  std::uint64_t sent = 0;
  long n = 0;
  auto cycles = [&](int count) {
    for (int k = 0; k < count; ++k) {
      n += allocations_on_this_thread_in([&] {
        link.rx_step(mono_now(), log);
        assembler.step(mono_now(), log, &mono_now);
      });
    }
  };
  for (std::uint32_t i = 0; i < 300; ++i) {
    const auto seq = static_cast<std::uint8_t>(i % 7 == 0 ? i + 1 : i);
    send(can::encode(can::EncoderFrame{static_cast<std::uint16_t>(i * 40), i * 1000, seq, 3},
                     static_cast<std::uint32_t>(c.scan_drive.encoder_id)));
    send(can::encode(can::WheelsFrame{0xFFFF00 + i * 3, i, seq, 1},
                     static_cast<std::uint32_t>(c.base.wheels_id)));
    send(can::encode(can::GyroFrame{1000, seq, 1}, static_cast<std::uint32_t>(c.base.gyro_id)));
    sent += 3;
    if (i % 20 == 19) cycles(3);
  }
  send(can::encode(can::GyroFrame{}, 0x7AB));
  can_frame bad = can::encode(can::GyroFrame{}, static_cast<std::uint32_t>(c.base.gyro_id));
  bad.len = 3;
  send(bad);
  cycles(3);
  ASSERT_EQ(hub->dropped(), 0u);
  EXPECT_EQ(n, 0);
  const nlohmann::json s = link.status();
  EXPECT_EQ(s["frames"]["drive"]["frames"].get<std::uint64_t>() +
                s["frames"]["wheels"]["frames"].get<std::uint64_t>() +
                s["frames"]["gyro"]["frames"].get<std::uint64_t>(),
            sent);
  EXPECT_GT(s["frames"]["drive"]["lost"].get<int>(), 0);
  EXPECT_GT(assembler.status(mono_now())["odometry"]["wheel_samples"].get<int>(), 0);
  link.stop();
}

// The whole assembly: drive samples, odometry and LMS lines in, move-compensated points out to
// the stream ring and finished 3D scans to the cloud pool (and a session recorder's tap).
TEST(RtAllocation, AssemblingLinesIntoScansAllocatesNothing) {
  config::YawscanConfig c;
  SpscRing<LmsLine> lines(64);
  SpscRing<DriveSample> drive(4096);
  SpscRing<WheelSample> wheels(4096);
  SpscRing<GyroSample> gyro(4096);
  SpscRing<StreamItem> stream(1 << 16);
  CloudPool pool(3, 70000, 1000);
  AssemblerInputs in;
  in.lines = &lines;
  in.drive = &drive;
  in.wheels = &wheels;
  in.gyro = &gyro;
  config::RecordingConfig rc;
  rc.dir = ::testing::TempDir() + "alloc-session-" + std::to_string(::getpid());
  auto recorder = SessionRecorder::open(rc, "s", "{}");
  ASSERT_TRUE(recorder.has_value()) << recorder.error().message;
  EventBell bell;  // rung per line: one write(2) when armed, no allocation
  Assembler assembler(c, in, AssemblerOutputs{&pool, &stream, &bell, recorder->get()});
  RtLog log(256);
  LmsLine line;
  line.count.values = 181;
  line.count.units = drivers::lms::Units::kMm;
  for (std::size_t i = 0; i < 181; ++i) line.raw[i] = static_cast<std::uint16_t>(2000 + 10 * i);
  line.timing.period = core::Nanos{13'333'333};
  const double speed = 75.0 * std::numbers::pi / 180.0;  // rad/s
  long n = 0;
  std::uint64_t finished = 0;
  const core::MonoTime t0 = core::mono_from_ns(1'000'000'000);
  for (int ms = 0; ms < 11'000; ++ms) {  // 11 s: two full yawing scans at 75 deg/s
    const core::MonoTime t = t0 + std::chrono::milliseconds(ms);
    const double angle = std::fmod(speed * ms * 1e-3, 2.0 * std::numbers::pi);
    drive.try_push(DriveSample{t, static_cast<std::uint32_t>(ms * 1000), angle, 0, 0});
    if (ms % 5 == 0) gyro.try_push(GyroSample{t, 0.1, true, 0});
    if (ms % 10 == 0) wheels.try_push(WheelSample{t, 0.005 * ms * 1e-1, 0.005 * ms * 1e-1, 0, 0});
    if (ms % 13 == 0 && ms > 100) {
      line.received = t;
      line.timing.sweep_end = t - std::chrono::milliseconds(21);
      line.seq++;
      lines.try_push(line);
    }
    n += allocations_on_this_thread_in([&] { assembler.step(t, log, &mono_now); });
    StreamItem p;
    while (stream.try_pop(p)) {
    }
    while (core::Cloud* cloud = pool.next_finished()) {
      ++finished;
      pool.release(cloud);
    }
  }
  EXPECT_EQ(n, 0);
  const nlohmann::json s = assembler.status(t0);
  EXPECT_GE(finished, 1u) << s.dump(1);
  EXPECT_GT(s["scans"]["points"].get<std::uint64_t>(), 100000u) << s.dump(1);
  EXPECT_EQ(s["scans"]["lines_no_drive"].get<std::uint64_t>(), 0u) << s.dump(1);
  EXPECT_GT((*recorder)->status()["lost"].get<std::uint64_t>(), 0u);  // never started: full
  (*recorder)->stop();
}

}  // namespace
}  // namespace yawscan::daemon
