// The wire format of the user-space GPIO chip (the simulator's, over a local SOCK_SEQPACKET
// socket; docs/protocols.md "GPIO lines"): one message per datagram, little-endian. A pure codec:
// decoding never allocates (names are views into the bytes) and refuses anything not canonical.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <variant>

namespace yawscan::drivers::gpio {

inline constexpr std::uint8_t kProtocolVersion = 1;
inline constexpr std::size_t kMaxNameLength = 63;  // line, chip and consumer names
inline constexpr std::size_t kMaxErrorText = 120;  // the sentence of a RequestError
inline constexpr std::size_t kMaxMessage = 160;    // no message is longer

// A line the host requested, numbered by the host (its request id, echoed in replies and events).
using LineHandle = std::uint32_t;

enum class EdgeSelect : std::uint8_t { kRising = 0, kFalling = 1, kBoth = 2 };

enum class MsgType : std::uint8_t {
  kHello = 0x01,          // host -> chip: first message of a session
  kChipInfo = 0x02,       // chip -> host: answer to Hello
  kRequestEdges = 0x03,   // host -> chip: a line as an input with edge events
  kRequestOutput = 0x04,  // host -> chip: a line as an output, at an initial value
  kRequestOk = 0x05,      // chip -> host: the request is granted
  kRequestError = 0x06,   // chip -> host: the request (or the session) is refused
  kEdgeEvent = 0x07,      // chip -> host: an edge on a requested input
  kSetOutput = 0x08,      // host -> chip: drive a requested output (no reply)
};

enum class RequestErrorCode : std::uint8_t {
  kUnknownLine = 1,  // no line of that name on the chip
  kBusy = 2,         // another consumer holds it, or this one asked twice
  kBadRequest = 3,   // no Hello first, wrong version, a handle used twice
};

struct Hello {
  std::uint8_t version = kProtocolVersion;
  std::string_view consumer;  // 0..63 printable ASCII, e.g. "yawscand"
};
struct ChipInfo {
  std::uint8_t version = kProtocolVersion;
  std::uint16_t num_lines = 0;
  std::string_view chip;  // 1..63
};
struct RequestEdges {
  LineHandle handle = 0;
  EdgeSelect edge = EdgeSelect::kRising;
  std::string_view line;  // 1..63
};
struct RequestOutput {
  LineHandle handle = 0;
  bool initial = false;
  std::string_view line;  // 1..63
};
struct RequestOk {
  LineHandle handle = 0;
  std::uint32_t offset = 0;  // the line's offset on the chip
};
struct RequestError {
  LineHandle handle = 0;
  RequestErrorCode code = RequestErrorCode::kBadRequest;
  std::string_view text;  // 0..120 printable ASCII: names the line, the chip and the fix
};
struct EdgeEvent {
  LineHandle handle = 0;
  bool rising = true;
  std::uint64_t seq = 0;   // per request, from 1: a gap means events were lost on the way
  std::int64_t ts_ns = 0;  // CLOCK_MONOTONIC nanoseconds of the edge (>= 0)
};
struct SetOutput {
  LineHandle handle = 0;
  bool value = false;
};

using Message = std::variant<Hello, ChipInfo, RequestEdges, RequestOutput, RequestOk, RequestError,
                             EdgeEvent, SetOutput>;

// Writes `m` into `out`; returns the bytes written, 0 if `out` is too small or a name or text is
// out of bounds (empty where it may not be, too long, not printable ASCII).
std::size_t encode(const Message& m, std::span<std::uint8_t> out);

// Decodes exactly one message; nullopt for a wrong length, an unknown type or enum value,
// non-zero reserved bytes, a bad name or a negative time. The views point into `bytes`.
std::optional<Message> decode(std::span<const std::uint8_t> bytes);

// Decodes only an edge event (the hot path): false for anything else.
bool decode_edge(std::span<const std::uint8_t> bytes, EdgeEvent& out);

const char* to_string(EdgeSelect edge);  // "rising", "falling", "both"

}  // namespace yawscan::drivers::gpio
