// libFuzzer target: the point stream's framer and decoder on arbitrary bytes. The bytes are
// decoded as one message and also fed to a framer in chunks (the first byte sets their size);
// whatever decodes must encode back to the very same bytes.
#include <cstdint>
#include <cstdlib>
#include <span>
#include <type_traits>
#include <variant>
#include <vector>

#include "yawscan/drivers/stream/stream_messages.hpp"

using namespace yawscan::drivers::stream;

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

std::vector<std::uint8_t> reencode(const Decoded& d) {
  std::vector<std::uint8_t> b;
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, Points>) {
          PointsWriter w(b);
          w.begin(m.header);
          for (std::size_t i = 0; i < m.count(); ++i) w.add(m.point(i));
          w.finish();
        } else if constexpr (std::is_same_v<T, ScanMarker>) {
          check(d.type == MsgType::kScanStart || d.type == MsgType::kScanEnd);
          encode(b, d.type, m);
        } else {
          encode(b, m);
        }
      },
      d.message);
  return b;
}

void check_message(std::span<const std::uint8_t> m) {
  const auto d = decode(m);
  if (!d) {
    check(d.error().code == yawscan::core::ErrorCode::kParse && !d.error().message.empty());
    return;
  }
  check(m.size() >= kHeaderSize && m.size() <= kMaxMessage);
  const auto b = reencode(*d);
  check(b.size() == m.size() && std::equal(b.begin(), b.end(), m.begin()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::span<const std::uint8_t> bytes(data + 1, size - 1);
  check_message(bytes);

  const std::size_t chunk = 1 + data[0] % 64;
  MessageFramer framer;
  std::size_t cut = 0;  // bytes handed out as messages
  for (std::size_t at = 0; at < bytes.size(); at += chunk) {
    framer.feed(bytes.subspan(at, std::min(chunk, bytes.size() - at)));
    for (;;) {
      const auto m = framer.next();
      if (!m) return 0;  // a broken stream: the connection would be closed
      if (m->empty()) break;
      check(m->size() >= kHeaderSize && m->size() <= kMaxMessage);
      check(std::equal(m->begin(), m->end(), bytes.begin() + static_cast<long>(cut)));
      cut += m->size();
      check_message(*m);
    }
  }
  check(cut + framer.buffered() == bytes.size());
  return 0;
}
