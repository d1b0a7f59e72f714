// The point stream's codec (see header; docs/protocols.md "Point stream").
#include "yawscan/drivers/stream/stream_messages.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <string>
#include <type_traits>

namespace yawscan::drivers::stream {

using core::make_error;

namespace {

// Little-endian field access; the byte order is fixed whatever the host's.
template <class T>
using UintOf = std::conditional_t<
    sizeof(T) == 8, std::uint64_t,
    std::conditional_t<sizeof(T) == 4, std::uint32_t,
                       std::conditional_t<sizeof(T) == 2, std::uint16_t, std::uint8_t>>>;

template <class T>
void store(std::uint8_t* p, T v) {
  const auto u = std::bit_cast<UintOf<T>>(v);
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(p, &u, sizeof u);
  } else {
    for (std::size_t i = 0; i < sizeof u; ++i) p[i] = static_cast<std::uint8_t>(u >> (8 * i));
  }
}

template <class T>
void put(std::vector<std::uint8_t>& out, T v) {
  const std::size_t at = out.size();
  out.resize(at + sizeof(T));
  store(out.data() + at, v);
}

template <class T>
T get(const std::uint8_t* p) {
  using U = UintOf<T>;
  U u = 0;
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(&u, p, sizeof u);
  } else {
    for (std::size_t i = 0; i < sizeof u; ++i) u |= static_cast<U>(static_cast<U>(p[i]) << (8 * i));
  }
  return std::bit_cast<T>(u);
}

// Reads fields in order; every read is bounds-checked against the message.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> m) : m_(m), pos_(kHeaderSize) {}
  template <class T>
  T read() {
    if (pos_ + sizeof(T) > m_.size()) {
      ok_ = false;
      return T{};
    }
    const T v = get<T>(m_.data() + pos_);
    pos_ += sizeof(T);
    return v;
  }
  std::span<const std::uint8_t> rest() const { return m_.subspan(std::min(pos_, m_.size())); }
  bool ok() const { return ok_; }
  bool at_end() const { return ok_ && pos_ == m_.size(); }
  void skip(std::size_t n) { pos_ += n; }

 private:
  std::span<const std::uint8_t> m_;
  std::size_t pos_;
  bool ok_ = true;
};

std::size_t begin_message(std::vector<std::uint8_t>& out, MsgType type) {
  const std::size_t start = out.size();
  put<std::uint32_t>(out, 0);  // size, patched by end_message
  put<std::uint16_t>(out, static_cast<std::uint16_t>(type));
  put<std::uint16_t>(out, 0);
  return start;
}

void end_message(std::vector<std::uint8_t>& out, std::size_t start) {
  store(out.data() + start, static_cast<std::uint32_t>(out.size() - start));
}

bool printable(std::string_view s) {
  for (const char c : s) {
    if (c < 0x20 || c > 0x7e) return false;
  }
  return true;
}

bool valid_frame(std::uint8_t f) { return f <= static_cast<std::uint8_t>(Frame::kWorld); }

tl::unexpected<core::Error> bad(const std::string& what) {
  return make_error(core::ErrorCode::kParse, what);
}

}  // namespace

WirePoint Points::point(std::size_t i) const {
  const std::uint8_t* p = body.data() + i * kPointSize;
  return WirePoint{get<std::uint32_t>(p), get<float>(p + 4), get<float>(p + 8), get<float>(p + 12),
                   get<float>(p + 16)};
}

void encode(std::vector<std::uint8_t>& out, const Hello& m) {
  const std::size_t start = begin_message(out, MsgType::kHello);
  put(out, kMagic);
  put(out, m.version_major);
  put(out, m.version_minor);
  put(out, m.server_time_ns);
  put(out, m.max_block_points);
  const std::size_t n = std::min(m.description.size(), kMaxDescription);
  put(out, static_cast<std::uint32_t>(n));
  out.insert(out.end(), m.description.begin(), m.description.begin() + static_cast<long>(n));
  end_message(out, start);
}

void encode(std::vector<std::uint8_t>& out, const Subscribe& m) {
  const std::size_t start = begin_message(out, MsgType::kSubscribe);
  put(out, m.version_major);
  put(out, static_cast<std::uint8_t>(m.frame));
  put(out, m.flags);
  put(out, m.decimation);
  put<std::uint16_t>(out, 0);
  end_message(out, start);
}

void encode(std::vector<std::uint8_t>& out, MsgType start_or_end, const ScanMarker& m) {
  const std::size_t start = begin_message(out, start_or_end);
  put(out, m.seq);
  put(out, m.time_ns);
  put(out, m.scan);
  put(out, m.points);
  for (const double v :
       {m.pose.qw, m.pose.qx, m.pose.qy, m.pose.qz, m.pose.tx, m.pose.ty, m.pose.tz}) {
    put(out, v);
  }
  end_message(out, start);
}

void encode(std::vector<std::uint8_t>& out, const Gap& m) {
  const std::size_t start = begin_message(out, MsgType::kGap);
  put(out, m.first_seq);
  put(out, m.missed);
  put(out, m.total_missed);
  end_message(out, start);
}

void encode(std::vector<std::uint8_t>& out, const Status& m) {
  const std::size_t start = begin_message(out, MsgType::kStatus);
  put(out, m.server_time_ns);
  put(out, m.points_in);
  put(out, m.ring_dropped);
  put(out, m.sent);
  put(out, m.dropped);
  put(out, m.queued);
  put(out, m.queue_capacity);
  put(out, m.clients);
  put<std::uint32_t>(out, 0);
  end_message(out, start);
}

void encode(std::vector<std::uint8_t>& out, const ErrorMsg& m) {
  const std::size_t start = begin_message(out, MsgType::kError);
  const std::string_view text = m.text.substr(0, kMaxErrorText);
  put(out, static_cast<std::uint16_t>(m.code));
  put(out, static_cast<std::uint16_t>(text.size()));
  for (const char c : text) {
    out.push_back(static_cast<std::uint8_t>(printable(std::string_view(&c, 1)) ? c : '?'));
  }
  end_message(out, start);
}

void PointsWriter::begin(const PointsHeader& h) {
  start_ = begin_message(out_, MsgType::kPoints);
  count_ = 0;
  put(out_, h.seq);
  put(out_, h.base_time_ns);
  put(out_, h.received_ns);
  put(out_, h.scan);
  put(out_, h.line);
  put(out_, static_cast<std::uint8_t>(h.frame));
  put<std::uint8_t>(out_, 0);
  put(out_, h.decimation);
  put<std::uint32_t>(out_, 0);  // count, patched by finish()
}

void PointsWriter::add(const WirePoint& p) {
  if (full()) return;
  const std::size_t at = out_.size();
  out_.resize(at + kPointSize);
  std::uint8_t* q = out_.data() + at;
  store(q, p.dt_ns);
  store(q + 4, p.a);
  store(q + 8, p.b);
  store(q + 12, p.c);
  store(q + 16, p.intensity);
  ++count_;
}

void PointsWriter::finish() {
  const std::size_t at = start_ + kHeaderSize + kPointsHeaderSize - 4;
  store(out_.data() + at, static_cast<std::uint32_t>(count_));
  end_message(out_, start_);
}

core::Expected<Decoded> decode(std::span<const std::uint8_t> m) {
  if (m.size() < kHeaderSize) return bad("message shorter than its 8-byte header");
  const auto size = get<std::uint32_t>(m.data());
  if (size != m.size()) return bad("message size field disagrees with its length");
  if (size > kMaxMessage) return bad("message longer than 64 KiB");
  const auto type = static_cast<MsgType>(get<std::uint16_t>(m.data() + 4));
  if (get<std::uint16_t>(m.data() + 6) != 0) return bad("header flags must be 0");
  Reader r(m);
  switch (type) {
    case MsgType::kHello: {
      if (r.read<std::uint32_t>() != kMagic) return bad("hello without the YWSS magic");
      Hello h;
      h.version_major = r.read<std::uint16_t>();
      h.version_minor = r.read<std::uint16_t>();
      h.server_time_ns = r.read<std::int64_t>();
      h.max_block_points = r.read<std::uint32_t>();
      const auto n = r.read<std::uint32_t>();
      const auto rest = r.rest();
      if (!r.ok() || n > kMaxDescription || rest.size() != n) return bad("malformed hello");
      h.description = std::string_view(reinterpret_cast<const char*>(rest.data()), n);
      return Decoded{type, h};
    }
    case MsgType::kSubscribe: {
      Subscribe s;
      s.version_major = r.read<std::uint16_t>();
      const auto frame = r.read<std::uint8_t>();
      s.flags = r.read<std::uint8_t>();
      s.decimation = r.read<std::uint16_t>();
      const auto reserved = r.read<std::uint16_t>();
      if (!r.at_end()) return bad("subscription of the wrong size");
      if (!valid_frame(frame)) return bad("subscription names an unknown frame");
      if ((s.flags & ~(kWantMarkers | kWantStatus)) != 0 || reserved != 0)
        return bad("subscription sets unknown flags");
      if (s.decimation < 1 || s.decimation > kMaxDecimation)
        return bad("subscription decimation outside 1..1000");
      s.frame = static_cast<Frame>(frame);
      return Decoded{type, s};
    }
    case MsgType::kPoints: {
      Points p;
      p.header.seq = r.read<std::uint64_t>();
      p.header.base_time_ns = r.read<std::int64_t>();
      p.header.received_ns = r.read<std::int64_t>();
      p.header.scan = r.read<std::uint32_t>();
      p.header.line = r.read<std::uint32_t>();
      const auto frame = r.read<std::uint8_t>();
      const auto reserved = r.read<std::uint8_t>();
      p.header.decimation = r.read<std::uint16_t>();
      const auto count = r.read<std::uint32_t>();
      if (!r.ok() || !valid_frame(frame) || reserved != 0 || p.header.decimation == 0 ||
          p.header.decimation > kMaxDecimation)
        return bad("malformed points header");
      p.header.frame = static_cast<Frame>(frame);
      p.body = r.rest();
      if (count > kMaxBlockPoints || p.body.size() != std::size_t{count} * kPointSize)
        return bad("points count disagrees with the message size");
      return Decoded{type, p};
    }
    case MsgType::kScanStart:
    case MsgType::kScanEnd: {
      ScanMarker s;
      s.seq = r.read<std::uint64_t>();
      s.time_ns = r.read<std::int64_t>();
      s.scan = r.read<std::uint32_t>();
      s.points = r.read<std::uint32_t>();
      s.pose.qw = r.read<double>();
      s.pose.qx = r.read<double>();
      s.pose.qy = r.read<double>();
      s.pose.qz = r.read<double>();
      s.pose.tx = r.read<double>();
      s.pose.ty = r.read<double>();
      s.pose.tz = r.read<double>();
      if (!r.at_end()) return bad("scan marker of the wrong size");
      return Decoded{type, s};
    }
    case MsgType::kGap: {
      Gap g;
      g.first_seq = r.read<std::uint64_t>();
      g.missed = r.read<std::uint64_t>();
      g.total_missed = r.read<std::uint64_t>();
      if (!r.at_end()) return bad("gap of the wrong size");
      return Decoded{type, g};
    }
    case MsgType::kStatus: {
      Status s;
      s.server_time_ns = r.read<std::int64_t>();
      s.points_in = r.read<std::uint64_t>();
      s.ring_dropped = r.read<std::uint64_t>();
      s.sent = r.read<std::uint64_t>();
      s.dropped = r.read<std::uint64_t>();
      s.queued = r.read<std::uint32_t>();
      s.queue_capacity = r.read<std::uint32_t>();
      s.clients = r.read<std::uint32_t>();
      const auto reserved = r.read<std::uint32_t>();
      if (!r.at_end() || reserved != 0) return bad("status of the wrong size");
      return Decoded{type, s};
    }
    case MsgType::kError: {
      ErrorMsg e;
      e.code = static_cast<ErrorCode>(r.read<std::uint16_t>());
      const auto n = r.read<std::uint16_t>();
      const auto rest = r.rest();
      if (!r.ok() || n > kMaxErrorText || rest.size() != n) return bad("malformed error message");
      e.text = std::string_view(reinterpret_cast<const char*>(rest.data()), n);
      if (!printable(e.text)) return bad("error text is not printable ASCII");
      return Decoded{type, e};
    }
  }
  return bad("unknown message type " + std::to_string(static_cast<unsigned>(type)));
}

void MessageFramer::feed(std::span<const std::uint8_t> bytes) {
  if (read_ > 0 && read_ == buffer_.size()) {
    buffer_.clear();
    read_ = 0;
  } else if (read_ > 64 * 1024 && read_ > buffer_.size() / 2) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<long>(read_));
    read_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

core::Expected<std::span<const std::uint8_t>> MessageFramer::next() {
  const std::size_t left = buffer_.size() - read_;
  if (left < 4) return std::span<const std::uint8_t>{};
  const auto size = get<std::uint32_t>(buffer_.data() + read_);
  if (size < kHeaderSize || size > limit_) {
    return bad("message size " + std::to_string(size) + " outside " + std::to_string(kHeaderSize) +
               ".." + std::to_string(limit_) + ": the stream is broken");
  }
  if (left < size) return std::span<const std::uint8_t>{};
  const std::span<const std::uint8_t> m(buffer_.data() + read_, size);
  read_ += size;
  return m;
}

std::string_view to_string(MsgType type) {
  switch (type) {
    case MsgType::kHello:
      return "hello";
    case MsgType::kSubscribe:
      return "subscribe";
    case MsgType::kPoints:
      return "points";
    case MsgType::kScanStart:
      return "scan_start";
    case MsgType::kScanEnd:
      return "scan_end";
    case MsgType::kGap:
      return "gap";
    case MsgType::kStatus:
      return "status";
    case MsgType::kError:
      return "error";
  }
  return "unknown";
}

std::string_view to_string(Frame frame) { return frame == Frame::kWorld ? "world" : "sensor"; }

}  // namespace yawscan::drivers::stream
