// Google Benchmark for the LMS 2xx codec: framer throughput on a B0 stream (compare with the
// 500 kbaud line rate of 50,000 bytes/s) and B0 decoding.
#include <benchmark/benchmark.h>

#include <vector>

#include "yawscan/daemon/lms_link.hpp"
#include "yawscan/drivers/lms/lms_framer.hpp"
#include "yawscan/drivers/lms/lms_messages.hpp"
#include "yawscan/drivers/lms/lms_timestamps.hpp"

namespace yawscan::drivers::lms {
namespace {

Bytes scan_telegram(std::size_t n) {
  Bytes data(2 + 2 * n);
  const std::uint16_t count = encode_count({static_cast<std::uint16_t>(n), false, 0, Units::kMm});
  data[0] = static_cast<std::uint8_t>(count & 0xFF);
  data[1] = static_cast<std::uint8_t>(count >> 8);
  for (std::size_t i = 0; i < n; ++i) {
    const auto v = static_cast<std::uint16_t>((1000 + 7 * i) & 0x1FFF);
    data[2 + 2 * i] = static_cast<std::uint8_t>(v & 0xFF);
    data[3 + 2 * i] = static_cast<std::uint8_t>(v >> 8);
  }
  return encode_reply(kScanData, data, 0x10);
}

void BM_FramerB0Stream(benchmark::State& state) {
  Bytes stream;
  for (int i = 0; i < 64; ++i) {
    const Bytes t = scan_telegram(static_cast<std::size_t>(state.range(0)));
    stream.insert(stream.end(), t.begin(), t.end());
  }
  Framer framer;
  std::size_t frames = 0;
  for (auto _ : state) {
    framer.feed(stream, [&](Framer::Event, const Frame&) { ++frames; });
  }
  benchmark::DoNotOptimize(frames);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(stream.size()));
  state.counters["x_500k_line"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(stream.size()) / 50000.0,
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FramerB0Stream)->Arg(181)->Arg(361)->Arg(401);

void BM_DecodeScan(benchmark::State& state) {
  const Bytes t = scan_telegram(361);
  Framer framer;
  Bytes frame_copy;
  Frame frame;
  framer.feed(
      t, [&](Framer::Event, const Frame& f) { frame_copy.assign(f.raw.begin(), f.raw.end()); });
  frame = Frame{frame_copy[1], frame_copy[4],
                std::span(frame_copy).subspan(5, frame_copy.size() - 7), frame_copy};
  Scan scan;
  for (auto _ : state) {
    benchmark::DoNotOptimize(decode_scan(frame, scan));
    int valid = 0;
    for (std::size_t i = 0; i < scan.count.values; ++i) {
      valid += decode_value(scan.raw[i], MeasuringMode::k8mFieldsDazzle).valid() ? 1 : 0;
    }
    benchmark::DoNotOptimize(valid);
  }
  state.SetItemsProcessed(state.iterations() * 361);
}
BENCHMARK(BM_DecodeScan);

// What lms_rx does between reading a telegram's last byte and the ring holding the scan:
// framing, B0 decoding, timestamping and the push of a 361-value LmsLine.
void BM_TelegramToRing(benchmark::State& state) {
  const Bytes t = scan_telegram(361);
  Framer framer;
  LmsTimestamper stamper;
  Scan scan;
  daemon::LmsLine line;
  daemon::SpscRing<daemon::LmsLine> ring(4);
  daemon::LmsLine out;
  std::int64_t now = 1'000'000'000;
  for (auto _ : state) {
    now += 26'666'667;
    framer.feed(t, [&](Framer::Event, const Frame& f) {
      if (!decode_scan(f, scan)) return;
      line.timing = stamper.stamp(core::mono_from_ns(now), f.raw.size(), 500000, scan.count,
                                  Variant{180, 50});
      line.count = scan.count;
      std::copy_n(scan.raw.begin(), scan.count.values, line.raw.begin());
      ring.try_push(line);
    });
    ring.try_pop(out);
  }
  benchmark::DoNotOptimize(out);
}
BENCHMARK(BM_TelegramToRing);

}  // namespace
}  // namespace yawscan::drivers::lms

BENCHMARK_MAIN();
