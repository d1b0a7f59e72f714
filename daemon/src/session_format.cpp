// Session recording codec (see header).
#include "yawscan/daemon/session_format.hpp"

#include <bit>
#include <cstring>
#include <type_traits>

namespace yawscan::daemon {

namespace {

enum Type : std::uint8_t {
  kDrive = 1,
  kIndex = 2,
  kWheels = 3,
  kGyro = 4,
  kIncline = 5,
  kLine = 6,
  kStep = 7,
  kLost = 8,
};

static_assert(std::endian::native == std::endian::little, "the recording is little-endian");

class Writer {
 public:
  explicit Writer(std::string& out) : out_(out) {}
  template <class T>
  void put(T v) {
    static_assert(std::is_arithmetic_v<T>);
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out_.append(b, sizeof(T));
  }
  void time(core::MonoTime t) { put<std::int64_t>(core::to_ns(t)); }

 private:
  std::string& out_;
};

class Reader {
 public:
  explicit Reader(std::string_view b) : b_(b) {}
  template <class T>
  T get() {
    T v{};
    if (pos_ + sizeof(T) > b_.size()) {
      ok_ = false;
      return v;
    }
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  core::MonoTime time() { return core::mono_from_ns(get<std::int64_t>()); }
  bool flag() {  // a bool: exactly 0 or 1
    const auto v = get<std::uint8_t>();
    if (v > 1) ok_ = false;
    return v == 1;
  }
  bool ok() const { return ok_; }
  bool done() const { return pos_ == b_.size(); }

 private:
  std::string_view b_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

void encode_payload(const SessionRecord& record, Writer& w, std::uint8_t& type) {
  std::visit(
      [&](const auto& r) {
        using T = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<T, DriveSample>) {
          type = kDrive;
          w.time(r.received);
          w.put(r.drive_us);
          w.put(r.angle_rad);
          w.put(r.status);
          w.put(r.lost_before);
        } else if constexpr (std::is_same_v<T, IndexEdge>) {
          type = kIndex;
          w.time(r.time);
          w.put<std::uint8_t>(r.rising ? 1 : 0);
          w.put(r.seq);
        } else if constexpr (std::is_same_v<T, WheelSample>) {
          type = kWheels;
          w.time(r.received);
          w.put(r.left_m);
          w.put(r.right_m);
          w.put(r.flags);
          w.put(r.lost_before);
        } else if constexpr (std::is_same_v<T, GyroSample>) {
          type = kGyro;
          w.time(r.received);
          w.put(r.yaw_rate_rad_s);
          w.put<std::uint8_t>(r.valid ? 1 : 0);
          w.put(r.lost_before);
        } else if constexpr (std::is_same_v<T, InclineSample>) {
          type = kIncline;
          w.time(r.received);
          w.put(r.pitch_rad);
          w.put(r.roll_rad);
          w.put<std::uint8_t>(r.valid ? 1 : 0);
        } else if constexpr (std::is_same_v<T, LmsLine>) {
          type = kLine;
          w.put(r.seq);
          w.time(r.received);
          w.time(r.timing.sweep_end);
          w.put<std::int64_t>(r.timing.raw_jitter.count());
          w.put<std::int64_t>(r.timing.period.count());
          w.put<std::int64_t>(r.timing.revolution);
          w.put<std::int32_t>(r.timing.revolutions);
          w.put(r.timing.start_deg);
          w.put(r.timing.step_deg);
          w.put<std::uint8_t>(r.timing.restarted ? 1 : 0);
          const std::uint16_t n = std::min<std::uint16_t>(r.count.values, drivers::lms::kMaxValues);
          w.put(n);
          w.put<std::uint8_t>(r.count.partial ? 1 : 0);
          w.put(r.count.partial_index);
          w.put<std::uint8_t>(r.count.units ? static_cast<std::uint8_t>(*r.count.units) : 255);
          w.put(static_cast<std::uint8_t>(r.mode));
          w.put(r.status);
          for (std::size_t i = 0; i < n; ++i) w.put(r.raw[i]);
        } else if constexpr (std::is_same_v<T, StepMark>) {
          type = kStep;
          w.time(r.now);
        } else {
          type = kLost;
          w.put(r.records);
        }
      },
      record);
}

bool decode_payload(std::uint8_t type, Reader& r, SessionRecord& out) {
  switch (type) {
    case kDrive: {
      DriveSample s;
      s.received = r.time();
      s.drive_us = r.get<std::uint32_t>();
      s.angle_rad = r.get<double>();
      s.status = r.get<std::uint8_t>();
      s.lost_before = r.get<std::uint32_t>();
      out = s;
      return true;
    }
    case kIndex: {
      IndexEdge e;
      e.time = r.time();
      e.rising = r.flag();
      e.seq = r.get<std::uint64_t>();
      out = e;
      return true;
    }
    case kWheels: {
      WheelSample s;
      s.received = r.time();
      s.left_m = r.get<double>();
      s.right_m = r.get<double>();
      s.flags = r.get<std::uint8_t>();
      s.lost_before = r.get<std::uint32_t>();
      out = s;
      return true;
    }
    case kGyro: {
      GyroSample s;
      s.received = r.time();
      s.yaw_rate_rad_s = r.get<double>();
      s.valid = r.flag();
      s.lost_before = r.get<std::uint32_t>();
      out = s;
      return true;
    }
    case kIncline: {
      InclineSample s;
      s.received = r.time();
      s.pitch_rad = r.get<double>();
      s.roll_rad = r.get<double>();
      s.valid = r.flag();
      out = s;
      return true;
    }
    case kLine: {
      LmsLine l;
      l.seq = r.get<std::uint64_t>();
      l.received = r.time();
      l.timing.sweep_end = r.time();
      l.timing.raw_jitter = core::Nanos{r.get<std::int64_t>()};
      l.timing.period = core::Nanos{r.get<std::int64_t>()};
      l.timing.revolution = r.get<std::int64_t>();
      l.timing.revolutions = r.get<std::int32_t>();
      l.timing.start_deg = r.get<double>();
      l.timing.step_deg = r.get<double>();
      l.timing.restarted = r.flag();
      const auto n = r.get<std::uint16_t>();
      if (n > drivers::lms::kMaxValues || l.timing.revolutions < 1 || l.timing.revolutions > 4) {
        return false;
      }
      l.count.values = n;
      l.count.partial = r.flag();
      l.count.partial_index = r.get<std::uint8_t>();
      const auto units = r.get<std::uint8_t>();
      if (units > 2 && units != 255) return false;  // 255: not given
      if (units <= 2) l.count.units = static_cast<drivers::lms::Units>(units);
      const auto mode = r.get<std::uint8_t>();
      if (!drivers::lms::known_measuring_mode(mode)) return false;
      l.mode = static_cast<drivers::lms::MeasuringMode>(mode);
      l.status = r.get<std::uint8_t>();
      for (std::size_t i = 0; i < n; ++i) l.raw[i] = r.get<std::uint16_t>();
      out = l;
      return true;
    }
    case kStep: {
      StepMark m;
      m.now = r.time();
      out = m;
      return true;
    }
    case kLost: {
      LostMark m;
      m.records = r.get<std::uint64_t>();
      out = m;
      return true;
    }
    default:
      return false;
  }
}

}  // namespace

std::string encode_session_header(std::string_view config_yaml) {
  std::string out(kSessionMagic);
  Writer w(out);
  w.put(static_cast<std::uint32_t>(config_yaml.size()));
  out.append(config_yaml);
  return out;
}

void encode_session_record(const SessionRecord& record, std::string& out) {
  std::string payload;
  Writer w(payload);
  std::uint8_t type = 0;
  encode_payload(record, w, type);
  Writer head(out);
  head.put(type);
  head.put(static_cast<std::uint16_t>(payload.size()));
  out += payload;
}

core::Expected<SessionReader> SessionReader::open(std::string_view bytes) {
  if (bytes.substr(0, kSessionMagic.size()) != kSessionMagic) {
    return core::make_error(core::ErrorCode::kParse,
                            "not a yawscan session recording (no YAWSESS1 magic)");
  }
  SessionReader s(bytes);
  Reader r(bytes.substr(kSessionMagic.size()));
  const auto length = r.get<std::uint32_t>();
  const std::size_t start = kSessionMagic.size() + 4;
  if (!r.ok() || length > bytes.size() - std::min(bytes.size(), start)) {
    return core::make_error(core::ErrorCode::kParse, "session header truncated");
  }
  s.config_yaml_ = std::string(bytes.substr(start, length));
  s.offset_ = start + length;
  return s;
}

core::Expected<bool> SessionReader::next(SessionRecord& out) {
  if (offset_ == bytes_.size()) return false;
  if (bytes_.size() - offset_ < 3) {
    return core::make_error(core::ErrorCode::kParse,
                            "record at byte " + std::to_string(offset_) + " truncated");
  }
  const auto type = static_cast<std::uint8_t>(bytes_[offset_]);
  std::uint16_t length = 0;
  std::memcpy(&length, bytes_.data() + offset_ + 1, 2);
  if (bytes_.size() - offset_ - 3 < length) {
    return core::make_error(core::ErrorCode::kParse,
                            "record at byte " + std::to_string(offset_) + " truncated");
  }
  Reader r(bytes_.substr(offset_ + 3, length));
  if (!decode_payload(type, r, out) || !r.ok() || !r.done()) {
    return core::make_error(core::ErrorCode::kParse, "record at byte " + std::to_string(offset_) +
                                                         ": malformed (type " +
                                                         std::to_string(type) + ")");
  }
  offset_ += 3 + length;
  return true;
}

}  // namespace yawscan::daemon
