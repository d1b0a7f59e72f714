// The point stream's codec on its hot paths: encoding one LMS line (181 points) into a points
// message, as the server does once per view, and a client walking a received block.
#include <benchmark/benchmark.h>

#include <vector>

#include "yawscan/drivers/stream/stream_messages.hpp"

namespace ws = yawscan::drivers::stream;

namespace {

constexpr std::size_t kBeams = 181;

void BM_EncodeLine(benchmark::State& state) {
  std::vector<std::uint8_t> out;
  out.reserve(64 * 1024);
  ws::PointsHeader h;
  for (auto _ : state) {
    out.clear();
    ws::PointsWriter w(out);
    w.begin(h);
    for (std::size_t i = 0; i < kBeams; ++i) {
      w.add({static_cast<std::uint32_t>(i * 37'000), 1.0f + static_cast<float>(i), 0.5f, 0.25f,
             0.75f});
    }
    w.finish();
    benchmark::DoNotOptimize(out.data());
    ++h.seq;
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kBeams));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(out.size()));
}
BENCHMARK(BM_EncodeLine);

void BM_DecodeLine(benchmark::State& state) {
  std::vector<std::uint8_t> bytes;
  ws::PointsWriter w(bytes);
  w.begin({});
  for (std::size_t i = 0; i < kBeams; ++i) w.add({static_cast<std::uint32_t>(i), 1, 2, 3, 4});
  w.finish();
  for (auto _ : state) {
    auto d = ws::decode(bytes);
    const auto& p = std::get<ws::Points>(d->message);
    float sum = 0;
    for (std::size_t i = 0; i < p.count(); ++i) sum += p.point(i).a;
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kBeams));
}
BENCHMARK(BM_DecodeLine);

}  // namespace

BENCHMARK_MAIN();
