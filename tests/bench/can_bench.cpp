// Google Benchmark for the CAN side: the frame decoders alone, and the whole can_rx step —
// frames from a user-space bus hub through CanLink::rx_step (receive, decode, sequence, rings)
// — in frames per second. Compare with the bus: 1 Mbit/s carries at most ~8,000 frames/s.
#include <benchmark/benchmark.h>

#include <thread>
#include <vector>

#include "yawscan/config/sections.hpp"
#include "yawscan/daemon/can_link.hpp"
#include "yawscan/daemon/rt/clock.hpp"
#include "yawscan/drivers/can/base_frames.hpp"
#include "yawscan/drivers/can/scan_drive_frames.hpp"
#include "yawscan/drivers/can/user_can_wire.hpp"
#include "yawscan/drivers/local_socket.hpp"

namespace yawscan::daemon {
namespace {

namespace can = drivers::can;

// A realistic mix: per millisecond one encoder frame, and the base's share at 100/200/20 Hz.
std::vector<can_frame> traffic(std::size_t n) {
  std::vector<can_frame> out;
  for (std::size_t i = 0; out.size() < n; ++i) {
    const auto seq = static_cast<std::uint8_t>(i);
    out.push_back(can::encode(can::EncoderFrame{static_cast<std::uint16_t>(i * 16 % 16384),
                                                static_cast<std::uint32_t>(i * 1000), seq, 3},
                              0x181));
    if (i % 5 == 0) out.push_back(can::encode(can::GyroFrame{1000, seq, 1}, 0x202));
    if (i % 10 == 0) {
      out.push_back(can::encode(
          can::WheelsFrame{static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i), seq, 1},
          0x201));
    }
  }
  out.resize(n);
  return out;
}

void BM_DecodeFrames(benchmark::State& state) {
  const auto frames = traffic(4096);
  std::size_t decoded = 0;
  for (auto _ : state) {
    for (const can_frame& f : frames) {
      switch (can::frame_id(f)) {
        case 0x181:
          decoded += can::decode_encoder(f).has_value();
          break;
        case 0x202:
          decoded += can::decode_gyro(f).has_value();
          break;
        default:
          decoded += can::decode_wheels(f).has_value();
      }
    }
    benchmark::DoNotOptimize(decoded);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(frames.size()));
}
BENCHMARK(BM_DecodeFrames);

void BM_CanRxStep(benchmark::State& state) {
  const std::string bus = "bench-" + std::to_string(::getpid());
  auto hub = drivers::LocalHub::open(can::user_can_address(bus));
  if (!hub) {
    state.SkipWithError(hub.error().message.c_str());
    return;
  }
  config::CanConfig c;
  c.backend = config::CanBackend::kUser;
  c.interface = bus;
  c.ring_capacity = 65536;
  CanLink link(c, config::ScanDriveConfig{}, config::BaseConfig{});
  link.start();
  while (hub->peers() == 0) hub->poll_once(std::chrono::milliseconds(10), {});
  RtLog log(256);
  const auto batch = static_cast<std::size_t>(state.range(0));
  const auto frames = traffic(batch);
  std::vector<can::UserCanMessage> messages;
  for (const auto& f : frames) messages.push_back(can::pack_user_can(f, mono_now()));
  DriveSample d;
  WheelSample w;
  GyroSample g;
  for (auto _ : state) {
    state.PauseTiming();
    for (const auto& m : messages) hub->broadcast(m);
    state.ResumeTiming();
    link.rx_step(mono_now(), log);
    state.PauseTiming();
    while (link.drive_ring().try_pop(d) || link.wheel_ring().try_pop(w) ||
           link.gyro_ring().try_pop(g)) {
    }
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(batch));
  link.stop();
}
BENCHMARK(BM_CanRxStep)->Arg(16)->Arg(64);

}  // namespace
}  // namespace yawscan::daemon

BENCHMARK_MAIN();
