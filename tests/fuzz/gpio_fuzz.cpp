// libFuzzer target: the user-space GPIO chip's message decoder on arbitrary bytes. Whatever it
// accepts must encode back to the very same bytes, and the edge fast path must agree with it.
#include <array>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "yawscan/drivers/gpio/gpio_messages.hpp"

using namespace yawscan::drivers::gpio;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  const auto m = decode(bytes);
  EdgeEvent fast;
  const bool is_edge = decode_edge(bytes, fast);
  if (!m) {
    if (is_edge) std::abort();
    return 0;
  }
  if (size > kMaxMessage) std::abort();
  std::array<std::uint8_t, kMaxMessage> out{};
  const std::size_t n = encode(*m, out);
  if (n != size) std::abort();
  for (std::size_t i = 0; i < n; ++i) {
    if (out[i] != data[i]) std::abort();
  }
  const auto* e = std::get_if<EdgeEvent>(&*m);
  if ((e != nullptr) != is_edge) std::abort();
  if (e && (e->handle != fast.handle || e->seq != fast.seq || e->ts_ns != fast.ts_ns ||
            e->rising != fast.rising || e->ts_ns < 0))
    std::abort();
  return 0;
}
