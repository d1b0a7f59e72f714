// The user-space GPIO chip's message codec (see header and docs/protocols.md "GPIO lines").
#include "yawscan/drivers/gpio/gpio_messages.hpp"

#include <algorithm>
#include <type_traits>

namespace yawscan::drivers::gpio {

namespace {

// Layout offsets shared by the request-like messages: type, one flag byte, two reserved bytes,
// a 32-bit handle, then the message's own fields.
constexpr std::size_t kHandleAt = 4;
constexpr std::size_t kAfterHandle = 8;
constexpr std::size_t kEdgeSize = 24;
constexpr std::size_t kRequestOkSize = 12;
constexpr std::size_t kSetOutputSize = 8;

bool printable(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c >= 0x20 && c <= 0x7E; });
}

bool name_ok(std::string_view s, std::size_t min_len, std::size_t max_len) {
  return s.size() >= min_len && s.size() <= max_len && printable(s);
}

void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
std::uint64_t get_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

// A length-prefixed string at `at`; the message must end right after it.
std::optional<std::string_view> get_tail_string(std::span<const std::uint8_t> b, std::size_t at,
                                                std::size_t min_len, std::size_t max_len) {
  if (b.size() < at + 1) return std::nullopt;
  const std::size_t len = b[at];
  if (b.size() != at + 1 + len) return std::nullopt;
  const std::string_view s(reinterpret_cast<const char*>(b.data() + at + 1), len);
  if (!name_ok(s, min_len, max_len)) return std::nullopt;
  return s;
}

std::size_t put_tail_string(std::span<std::uint8_t> out, std::size_t at, std::string_view s) {
  if (out.size() < at + 1 + s.size()) return 0;
  out[at] = static_cast<std::uint8_t>(s.size());
  std::copy(s.begin(), s.end(), out.begin() + static_cast<std::ptrdiff_t>(at + 1));
  return at + 1 + s.size();
}

// Type, flag byte, two zero bytes, handle.
std::size_t put_head(std::span<std::uint8_t> out, MsgType t, std::uint8_t flag, LineHandle h,
                     std::size_t need) {
  if (out.size() < need) return 0;
  out[0] = static_cast<std::uint8_t>(t);
  out[1] = flag;
  out[2] = 0;
  out[3] = 0;
  put_u32(out.data() + kHandleAt, h);
  return kAfterHandle;
}

bool reserved_zero(std::span<const std::uint8_t> b) { return b[2] == 0 && b[3] == 0; }

std::optional<bool> get_bool(std::uint8_t v) {
  if (v > 1) return std::nullopt;
  return v == 1;
}

}  // namespace

std::size_t encode(const Message& m, std::span<std::uint8_t> out) {
  return std::visit(
      [&](const auto& msg) -> std::size_t {
        using T = std::decay_t<decltype(msg)>;
        if constexpr (std::is_same_v<T, Hello>) {
          if (!name_ok(msg.consumer, 0, kMaxNameLength) || out.size() < 2) return 0;
          out[0] = static_cast<std::uint8_t>(MsgType::kHello);
          out[1] = msg.version;
          return put_tail_string(out, 2, msg.consumer);
        } else if constexpr (std::is_same_v<T, ChipInfo>) {
          if (!name_ok(msg.chip, 1, kMaxNameLength) || out.size() < 4) return 0;
          out[0] = static_cast<std::uint8_t>(MsgType::kChipInfo);
          out[1] = msg.version;
          put_u16(out.data() + 2, msg.num_lines);
          return put_tail_string(out, 4, msg.chip);
        } else if constexpr (std::is_same_v<T, RequestEdges>) {
          if (!name_ok(msg.line, 1, kMaxNameLength)) return 0;
          if (put_head(out, MsgType::kRequestEdges, static_cast<std::uint8_t>(msg.edge), msg.handle,
                       kAfterHandle) == 0)
            return 0;
          return put_tail_string(out, kAfterHandle, msg.line);
        } else if constexpr (std::is_same_v<T, RequestOutput>) {
          if (!name_ok(msg.line, 1, kMaxNameLength)) return 0;
          if (put_head(out, MsgType::kRequestOutput, msg.initial ? 1 : 0, msg.handle,
                       kAfterHandle) == 0)
            return 0;
          return put_tail_string(out, kAfterHandle, msg.line);
        } else if constexpr (std::is_same_v<T, RequestOk>) {
          if (put_head(out, MsgType::kRequestOk, 0, msg.handle, kRequestOkSize) == 0) return 0;
          put_u32(out.data() + kAfterHandle, msg.offset);
          return kRequestOkSize;
        } else if constexpr (std::is_same_v<T, RequestError>) {
          if (!name_ok(msg.text, 0, kMaxErrorText)) return 0;
          if (put_head(out, MsgType::kRequestError, static_cast<std::uint8_t>(msg.code), msg.handle,
                       kAfterHandle) == 0)
            return 0;
          return put_tail_string(out, kAfterHandle, msg.text);
        } else if constexpr (std::is_same_v<T, EdgeEvent>) {
          if (msg.ts_ns < 0) return 0;
          if (put_head(out, MsgType::kEdgeEvent, msg.rising ? 0 : 1, msg.handle, kEdgeSize) == 0)
            return 0;
          put_u64(out.data() + 8, msg.seq);
          put_u64(out.data() + 16, static_cast<std::uint64_t>(msg.ts_ns));
          return kEdgeSize;
        } else {
          static_assert(std::is_same_v<T, SetOutput>);
          return put_head(out, MsgType::kSetOutput, msg.value ? 1 : 0, msg.handle, kSetOutputSize);
        }
      },
      m);
}

bool decode_edge(std::span<const std::uint8_t> b, EdgeEvent& out) {
  if (b.size() != kEdgeSize || b[0] != static_cast<std::uint8_t>(MsgType::kEdgeEvent) || b[1] > 1 ||
      !reserved_zero(b))
    return false;
  const std::uint64_t ts = get_u64(b.data() + 16);
  if (ts > static_cast<std::uint64_t>(INT64_MAX)) return false;
  out.handle = get_u32(b.data() + kHandleAt);
  out.rising = b[1] == 0;
  out.seq = get_u64(b.data() + 8);
  out.ts_ns = static_cast<std::int64_t>(ts);
  return true;
}

std::optional<Message> decode(std::span<const std::uint8_t> b) {
  if (b.size() < 2) return std::nullopt;
  switch (static_cast<MsgType>(b[0])) {
    case MsgType::kHello: {
      auto s = get_tail_string(b, 2, 0, kMaxNameLength);
      if (!s) return std::nullopt;
      return Hello{b[1], *s};
    }
    case MsgType::kChipInfo: {
      if (b.size() < 4) return std::nullopt;
      auto s = get_tail_string(b, 4, 1, kMaxNameLength);
      if (!s) return std::nullopt;
      return ChipInfo{b[1], get_u16(b.data() + 2), *s};
    }
    case MsgType::kRequestEdges: {
      if (b.size() < kAfterHandle || !reserved_zero(b) || b[1] > 2) return std::nullopt;
      auto s = get_tail_string(b, kAfterHandle, 1, kMaxNameLength);
      if (!s) return std::nullopt;
      return RequestEdges{get_u32(b.data() + kHandleAt), static_cast<EdgeSelect>(b[1]), *s};
    }
    case MsgType::kRequestOutput: {
      if (b.size() < kAfterHandle || !reserved_zero(b)) return std::nullopt;
      auto v = get_bool(b[1]);
      auto s = get_tail_string(b, kAfterHandle, 1, kMaxNameLength);
      if (!v || !s) return std::nullopt;
      return RequestOutput{get_u32(b.data() + kHandleAt), *v, *s};
    }
    case MsgType::kRequestOk:
      if (b.size() != kRequestOkSize || !reserved_zero(b) || b[1] != 0) return std::nullopt;
      return RequestOk{get_u32(b.data() + kHandleAt), get_u32(b.data() + kAfterHandle)};
    case MsgType::kRequestError: {
      if (b.size() < kAfterHandle || !reserved_zero(b) || b[1] < 1 || b[1] > 3) return std::nullopt;
      auto s = get_tail_string(b, kAfterHandle, 0, kMaxErrorText);
      if (!s) return std::nullopt;
      return RequestError{get_u32(b.data() + kHandleAt), static_cast<RequestErrorCode>(b[1]), *s};
    }
    case MsgType::kEdgeEvent: {
      EdgeEvent e;
      if (!decode_edge(b, e)) return std::nullopt;
      return e;
    }
    case MsgType::kSetOutput: {
      if (b.size() != kSetOutputSize || !reserved_zero(b)) return std::nullopt;
      auto v = get_bool(b[1]);
      if (!v) return std::nullopt;
      return SetOutput{get_u32(b.data() + kHandleAt), *v};
    }
  }
  return std::nullopt;
}

const char* to_string(EdgeSelect edge) {
  switch (edge) {
    case EdgeSelect::kRising:
      return "rising";
    case EdgeSelect::kFalling:
      return "falling";
    case EdgeSelect::kBoth:
      return "both";
  }
  return "?";
}

}  // namespace yawscan::drivers::gpio
