// Shared codec pieces (see codec_util.hpp).
#include "codec_util.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <limits>

namespace yawscan::core::formats::detail {

tl::unexpected<Error> parse_error(std::string message) {
  return make_error(ErrorCode::kParse, std::move(message));
}

std::string quoted(std::string_view s) {
  std::string q = "'" + std::string(s.substr(0, 80)) + (s.size() > 80 ? "...'" : "'");
  for (char& c : q)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7F) c = '?';
  return q;
}

// ---- Numbers as text.

namespace {
template <class T, class... Args>
void append_chars(std::string& out, T v, Args... args) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, args...);
  out.append(buf, r.ptr);
}
}  // namespace

void append_float(std::string& out, float v) {
  append_chars(out, v, std::chars_format::general, 9);
}
void append_double(std::string& out, double v, int precision) {
  append_chars(out, v, std::chars_format::general, precision);
}
void append_uint(std::string& out, std::uint64_t v) { append_chars(out, v); }

void append_seconds(std::string& out, std::int64_t ns) {
  std::uint64_t mag = static_cast<std::uint64_t>(ns);
  if (ns < 0) {
    out.push_back('-');
    mag = ~mag + 1;  // |ns|, also for INT64_MIN
  }
  append_uint(out, mag / 1000000000u);
  out.push_back('.');
  char frac[9];
  std::uint64_t f = mag % 1000000000u;
  for (int i = 8; i >= 0; --i) {
    frac[i] = static_cast<char>('0' + f % 10);
    f /= 10;
  }
  out.append(frac, sizeof frac);
}

std::optional<double> parse_double(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc{} || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<std::uint64_t> parse_uint(std::string_view s) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc{} || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<std::int64_t> parse_seconds(std::string_view s) {
  // Exact path: [-]digits[.digits], at most 10 integer and 9 fraction digits.
  std::string_view t = s;
  const bool negative = !t.empty() && t[0] == '-';
  if (negative) t.remove_prefix(1);
  const std::size_t dot = t.find('.');
  const std::string_view whole = t.substr(0, dot);
  const std::string_view frac = dot == std::string_view::npos ? "" : t.substr(dot + 1);
  auto digits = [](std::string_view d) {
    for (char c : d)
      if (c < '0' || c > '9') return false;
    return true;
  };
  if (!whole.empty() && whole.size() <= 10 && frac.size() <= 9 && digits(whole) && digits(frac)) {
    std::int64_t w = 0;
    for (char c : whole) w = w * 10 + (c - '0');
    std::int64_t f = 0;
    for (std::size_t i = 0; i < 9; ++i) f = f * 10 + (i < frac.size() ? frac[i] - '0' : 0);
    if (static_cast<double>(w) > kMaxSeconds) return std::nullopt;
    const std::int64_t ns = w * 1000000000 + f;
    return negative ? -ns : ns;
  }
  const auto d = parse_double(s);
  if (!d) return std::nullopt;
  return seconds_to_ns(*d);
}

double ns_to_seconds(std::int64_t ns) { return static_cast<double>(ns) / 1e9; }

Expected<void> push_point(Cloud& cloud, const PointFields& f, const std::string& what) {
  const auto time = seconds_to_ns(f.time_s);
  const auto line = to_u32(f.line);
  const auto beam = to_u16(f.beam);
  if (!time || !line || !beam) {
    return parse_error(what + ": " +
                       (!time   ? "time is not a finite number of seconds within 9.2e9"
                        : !line ? "line is not an integer 0..4294967295"
                                : "beam is not an integer 0..65535"));
  }
  CloudPoint p;
  p.world = {to_float(f.x), to_float(f.y), to_float(f.z)};
  p.sensor = {to_float(f.sx), to_float(f.sy), to_float(f.sz)};
  p.range_m = to_float(f.range);
  p.theta_rad = to_float(f.theta);
  p.phi_rad = to_float(f.phi);
  p.intensity = to_float(f.intensity);
  p.time = mono_from_ns(*time);
  p.line = *line;
  p.beam = *beam;
  cloud.push(p);
  return {};
}

std::optional<std::int64_t> seconds_to_ns(double s) {
  if (!std::isfinite(s) || std::fabs(s) > kMaxSeconds) return std::nullopt;
  return std::llround(s * 1e9);
}

float to_float(double v) {
  constexpr double kMax = static_cast<double>(std::numeric_limits<float>::max());
  if (v > kMax) return std::numeric_limits<float>::infinity();
  if (v < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(v);  // also NaN
}

namespace {
template <class T>
std::optional<T> to_unsigned(double v) {
  static_assert(sizeof(T) <= 4);
  if (!(v >= 0.0 && v <= static_cast<double>(std::numeric_limits<T>::max()))) return std::nullopt;
  if (v != std::trunc(v)) return std::nullopt;
  return static_cast<T>(v);
}
}  // namespace

std::optional<std::uint32_t> to_u32(double v) { return to_unsigned<std::uint32_t>(v); }
std::optional<std::uint16_t> to_u16(double v) { return to_unsigned<std::uint16_t>(v); }

// ---- Scalars in bytes.

std::size_t scalar_size(Scalar s) {
  switch (s) {
    case Scalar::kI8:
    case Scalar::kU8:
      return 1;
    case Scalar::kI16:
    case Scalar::kU16:
      return 2;
    case Scalar::kI32:
    case Scalar::kU32:
    case Scalar::kF32:
      return 4;
    case Scalar::kI64:
    case Scalar::kU64:
    case Scalar::kF64:
      return 8;
  }
  return 1;
}

bool scalar_is_integer(Scalar s) { return s != Scalar::kF32 && s != Scalar::kF64; }

double load_scalar(const unsigned char* p, Scalar s, bool big_endian) {
  const std::size_t n = scalar_size(s);
  std::uint64_t bits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    bits |= std::uint64_t{p[big_endian ? n - 1 - i : i]} << (8 * i);
  }
  switch (s) {
    case Scalar::kI8:
      return static_cast<std::int8_t>(bits);
    case Scalar::kU8:
      return static_cast<std::uint8_t>(bits);
    case Scalar::kI16:
      return static_cast<std::int16_t>(bits);
    case Scalar::kU16:
      return static_cast<std::uint16_t>(bits);
    case Scalar::kI32:
      return static_cast<std::int32_t>(bits);
    case Scalar::kU32:
      return static_cast<std::uint32_t>(bits);
    case Scalar::kI64:
      return static_cast<double>(static_cast<std::int64_t>(bits));
    case Scalar::kU64:
      return static_cast<double>(bits);
    case Scalar::kF32:
      return static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(bits)));
    case Scalar::kF64:
      return std::bit_cast<double>(bits);
  }
  return 0.0;
}

template <class T>
void put_le(std::string& out, T v) {
  using U = std::conditional_t<sizeof(T) == 8, std::uint64_t,
                               std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint16_t>>;
  const U bits = std::bit_cast<U>(v);
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out.push_back(static_cast<char>((bits >> (8 * i)) & 0xFF));
  }
}
template void put_le<float>(std::string&, float);
template void put_le<double>(std::string&, double);
template void put_le<std::uint16_t>(std::string&, std::uint16_t);
template void put_le<std::uint32_t>(std::string&, std::uint32_t);

// ---- Text scanning.

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

bool TokenCursor::next(std::string_view& token) {
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (pos_ < text_.size() && space(text_[pos_])) {
    if (text_[pos_] == '\n') ++line_;
    ++pos_;
  }
  if (pos_ >= text_.size()) return false;
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !space(text_[pos_])) ++pos_;
  token = text_.substr(start, pos_ - start);
  return true;
}

// ---- Rotations.

std::optional<Eigen::Quaterniond> unit_quaternion(double w, double x, double y, double z) {
  Eigen::Quaterniond q(w, x, y, z);
  const double n = q.norm();
  if (!std::isfinite(n) || n < 1e-12) return std::nullopt;
  if (std::fabs(n - 1.0) > 1e-9) q.coeffs() /= n;
  return q;
}

// ---- Metadata lines.

namespace {

std::string_view pattern_name(ScanPattern p) {
  return p == ScanPattern::kYawingTop ? "yawing_top" : "yawing";
}

void append_doubles(std::string& out, std::initializer_list<double> values) {
  for (double v : values) {
    out.push_back(' ');
    append_double(out, v);
  }
}

// Reads `n` doubles from words[first...]; false if missing or not numbers.
bool read_doubles(const std::vector<std::string_view>& words, std::size_t first, std::size_t n,
                  double* out) {
  if (words.size() != first + n) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const auto v = parse_double(words[first + i]);
    if (!v || !std::isfinite(*v)) return false;
    out[i] = *v;
  }
  return true;
}

}  // namespace

void append_metadata(std::string& out, std::string_view prefix, const Cloud& cloud) {
  out.append(prefix).append("yawscan cloud 1\n");
  out.append(prefix).append("scan ");
  append_uint(out, cloud.index);
  out.append(" pattern ").append(pattern_name(cloud.pattern)).push_back('\n');

  const auto& o = cloud.origin;
  out.append(prefix).append("origin ");
  append_seconds(out, to_ns(o.time));
  append_doubles(out, {o.translation.x(), o.translation.y(), o.translation.z(), o.rotation.w(),
                       o.rotation.x(), o.rotation.y(), o.rotation.z()});
  out.push_back('\n');

  const Eigen::Vector3d d = cloud.mount.drive_in_base.translation();
  const Eigen::Quaterniond dq(cloud.mount.drive_in_base.linear());
  const Eigen::Vector3d& l = cloud.mount.lms_in_drive;
  out.append(prefix).append("mount");
  append_doubles(out, {d.x(), d.y(), d.z(), dq.w(), dq.x(), dq.y(), dq.z(), l.x(), l.y(), l.z()});
  out.push_back('\n');

  out.append(prefix).append("dropped ");
  append_uint(out, cloud.dropped);
  out.push_back('\n');
}

Expected<bool> apply_metadata(std::string_view body, MetadataState& state, Cloud& cloud) {
  const auto words = split_words(body);
  if (words.empty()) return false;
  if (words.size() >= 2 && words[0] == "yawscan" && words[1] == "cloud") {
    if (words.size() != 3 || words[2] != "1") {
      return parse_error("unsupported yawscan cloud version " + quoted(body) +
                         " (this build reads version 1)");
    }
    state.marker = true;
    return true;
  }
  if (!state.marker) return false;
  const std::string_view key = words[0];
  if (key == "scan") {
    const auto index = words.size() == 4 ? parse_uint(words[1]) : std::nullopt;
    if (!index || words[2] != "pattern" || (words[3] != "yawing" && words[3] != "yawing_top")) {
      return parse_error("bad 'scan' line " + quoted(body) +
                         " (expected: scan INDEX pattern yawing|yawing_top)");
    }
    cloud.index = *index;
    cloud.pattern = words[3] == "yawing" ? ScanPattern::kYawing : ScanPattern::kYawingTop;
    cloud.mount.pattern = cloud.pattern;
    return true;
  }
  if (key == "origin") {
    const auto t = words.size() == 9 ? parse_seconds(words[1]) : std::nullopt;
    double v[7];
    std::optional<Eigen::Quaterniond> q;
    if (t && read_doubles(words, 2, 7, v)) q = unit_quaternion(v[3], v[4], v[5], v[6]);
    if (!q) {
      return parse_error("bad 'origin' line " + quoted(body) +
                         " (expected: origin T_S TX TY TZ QW QX QY QZ, a non-zero quaternion)");
    }
    cloud.origin.time = mono_from_ns(*t);
    cloud.origin.translation = {v[0], v[1], v[2]};
    cloud.origin.rotation = *q;
    return true;
  }
  if (key == "mount") {
    double v[10];
    std::optional<Eigen::Quaterniond> q;
    if (read_doubles(words, 1, 10, v)) q = unit_quaternion(v[3], v[4], v[5], v[6]);
    if (!q) {
      return parse_error("bad 'mount' line " + quoted(body) +
                         " (expected: mount DX DY DZ DQW DQX DQY DQZ LX LY LZ)");
    }
    Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
    d.linear() = q->toRotationMatrix();
    d.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    cloud.mount.drive_in_base = d;
    cloud.mount.lms_in_drive = {v[7], v[8], v[9]};
    return true;
  }
  if (key == "dropped") {
    const auto n = words.size() == 2 ? parse_uint(words[1]) : std::nullopt;
    if (!n) return parse_error("bad 'dropped' line " + quoted(body));
    cloud.dropped = *n;
    return true;
  }
  return false;  // another comment
}

}  // namespace yawscan::core::formats::detail
