// The live point stream's wire format (docs/protocols.md "Point stream"): length-prefixed,
// little-endian messages over TCP. A pure codec: encoders append to a byte vector, the framer cuts
// a byte stream into messages, decode() turns one into a typed view (no allocation, point data
// stays in the caller's bytes) and refuses anything not canonical.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <variant>
#include <vector>

#include "yawscan/core/error.hpp"

namespace yawscan::drivers::stream {

inline constexpr std::uint32_t kMagic = 0x53535759;  // "YWSS" as bytes on the wire
inline constexpr std::uint16_t kVersionMajor = 1;    // incompatible changes
inline constexpr std::uint16_t kVersionMinor = 0;    // additions a v1 client may ignore
inline constexpr std::size_t kHeaderSize = 8;        // u32 size, u16 type, u16 flags (0)
inline constexpr std::size_t kMaxMessage = 64 * 1024;
inline constexpr std::size_t kMaxClientMessage = 64;  // client -> server
inline constexpr std::size_t kPointSize = 20;         // u32 dt_ns + 4 x f32
inline constexpr std::size_t kPointsHeaderSize = 40;  // after the message header
inline constexpr std::size_t kMaxBlockPoints =
    (kMaxMessage - kHeaderSize - kPointsHeaderSize) / kPointSize;
inline constexpr std::size_t kMaxDescription = 16 * 1024;
inline constexpr std::size_t kMaxErrorText = 240;
inline constexpr std::uint16_t kMaxDecimation = 1000;  // subscribe and points: 1..1000

enum class MsgType : std::uint16_t {
  kHello = 1,      // server -> client, first message
  kSubscribe = 2,  // client -> server, once after the hello (again to change the view)
  kPoints = 3,     // server -> client: a block of points (one LMS line or part of one)
  kScanStart = 4,  // server -> client: a 3D scan begins, with the pose at its first line
  kScanEnd = 5,    // server -> client: a 3D scan ended, with its point count and last pose
  kGap = 6,        // server -> client: blocks this client lost because it read too slowly
  kStatus = 7,     // server -> client: periodic counters
  kError = 8,      // server -> client: why the server closes the connection
};

enum class Frame : std::uint8_t {
  kSensor = 0,  // (r, theta, phi, i): range, drive angle, beam angle, intensity (paper 000 §5)
  kWorld = 1,   // (x, y, z, i): move-compensated, in the odometry's world frame
};

enum class ErrorCode : std::uint16_t {
  kBadMessage = 1,  // malformed, unknown or too long
  kBadVersion = 2,  // the client speaks another major version
  kTooManyClients = 3,
  kIdle = 4,  // no subscription, or nothing read, within the idle timeout
  kShuttingDown = 5,
};

// Subscription flags.
inline constexpr std::uint8_t kWantMarkers = 0x01;  // scan start / end messages
inline constexpr std::uint8_t kWantStatus = 0x02;   // periodic status messages

struct Hello {
  std::uint16_t version_major = kVersionMajor;
  std::uint16_t version_minor = kVersionMinor;
  std::int64_t server_time_ns = 0;     // the server's CLOCK_MONOTONIC when it sent this
  std::uint32_t max_block_points = 0;  // no points block holds more
  std::string_view description;        // UTF-8 JSON object: sensor, pattern, mount, daemon
};

struct Subscribe {
  std::uint16_t version_major = kVersionMajor;
  Frame frame = Frame::kSensor;
  std::uint8_t flags = kWantMarkers | kWantStatus;
  std::uint16_t decimation = 1;  // keep every n-th point of each block (1..kMaxDecimation)
};

struct WirePoint {
  std::uint32_t dt_ns = 0;    // after the block's base time
  float a = 0, b = 0, c = 0;  // sensor: r [m], theta [rad], phi [rad]; world: x, y, z [m]
  float intensity = 0;
};

struct PointsHeader {
  std::uint64_t seq = 0;          // the server's data-message sequence (shared by all clients)
  std::int64_t base_time_ns = 0;  // CLOCK_MONOTONIC of the block's first point
  std::int64_t received_ns = 0;   // CLOCK_MONOTONIC of the LMS telegram's last byte
  std::uint32_t scan = 0;         // the 3D scan the points belong to
  std::uint32_t line = 0;         // the LMS line's sequence number
  Frame frame = Frame::kSensor;
  std::uint16_t decimation = 1;
};

struct Points {
  PointsHeader header;
  std::span<const std::uint8_t> body;  // count() points of kPointSize bytes
  std::size_t count() const { return body.size() / kPointSize; }
  WirePoint point(std::size_t i) const;
};

struct Pose {
  double qw = 1, qx = 0, qy = 0, qz = 0;  // rotation world <- base
  double tx = 0, ty = 0, tz = 0;          // base origin in the world [m]
};

struct ScanMarker {
  std::uint64_t seq = 0;
  std::int64_t time_ns = 0;  // start: the first line's time; end: the last line's
  std::uint32_t scan = 0;
  std::uint32_t points = 0;  // end: points streamed for the scan (before decimation); start: 0
  Pose pose;
};

struct Gap {
  std::uint64_t first_seq = 0;     // the first data message lost
  std::uint64_t missed = 0;        // how many data messages were lost in this gap
  std::uint64_t total_missed = 0;  // since the connection began
};

struct Status {
  std::int64_t server_time_ns = 0;
  std::uint64_t points_in = 0;       // points the server took from the assembler
  std::uint64_t ring_dropped = 0;    // points the assembler could not hand over (server slow)
  std::uint64_t sent = 0;            // data messages sent to this client
  std::uint64_t dropped = 0;         // data messages this client lost
  std::uint32_t queued = 0;          // waiting for this client now
  std::uint32_t queue_capacity = 0;  // stream.client_queue_blocks
  std::uint32_t clients = 0;
};

struct ErrorMsg {
  ErrorCode code = ErrorCode::kBadMessage;
  std::string_view text;  // printable ASCII, <= kMaxErrorText
};

using Message = std::variant<Hello, Subscribe, Points, ScanMarker, Gap, Status, ErrorMsg>;

// The type of a decoded message (kScanStart and kScanEnd share ScanMarker).
struct Decoded {
  MsgType type;
  Message message;
};

// Encoders append one whole message.
void encode(std::vector<std::uint8_t>& out, const Hello& m);
void encode(std::vector<std::uint8_t>& out, const Subscribe& m);
void encode(std::vector<std::uint8_t>& out, MsgType start_or_end, const ScanMarker& m);
void encode(std::vector<std::uint8_t>& out, const Gap& m);
void encode(std::vector<std::uint8_t>& out, const Status& m);
void encode(std::vector<std::uint8_t>& out, const ErrorMsg& m);

// Builds one points message in place: begin, add up to kMaxBlockPoints points, finish.
class PointsWriter {
 public:
  explicit PointsWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  void begin(const PointsHeader& header);
  void add(const WirePoint& p);
  std::size_t count() const { return count_; }
  bool full() const { return count_ >= kMaxBlockPoints; }
  void finish();  // writes the size; an empty block is still a valid message

 private:
  std::vector<std::uint8_t>& out_;
  std::size_t start_ = 0;
  std::size_t count_ = 0;
};

// Decodes one whole message (its header included), as cut by the framer.
core::Expected<Decoded> decode(std::span<const std::uint8_t> message);

// Cuts a byte stream into messages. A size outside [kHeaderSize, limit] cannot be resynchronised
// on a stream: the framer then reports an error and the connection must be closed.
class MessageFramer {
 public:
  explicit MessageFramer(std::size_t limit = kMaxMessage) : limit_(limit) {}
  void feed(std::span<const std::uint8_t> bytes);
  // The next whole message (valid until the next feed/next call), an empty span when none is
  // complete yet, or an error when the stream is broken.
  core::Expected<std::span<const std::uint8_t>> next();
  std::size_t buffered() const { return buffer_.size() - read_; }

 private:
  std::size_t limit_;
  std::vector<std::uint8_t> buffer_;
  std::size_t read_ = 0;
};

std::string_view to_string(MsgType type);
std::string_view to_string(Frame frame);

}  // namespace yawscan::drivers::stream
