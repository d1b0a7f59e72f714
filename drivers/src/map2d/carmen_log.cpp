// CARMEN log files (see header).
#include "yawscan/drivers/map2d/carmen_log.hpp"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <memory>

#include "yawscan/drivers/file_io.hpp"

namespace yawscan::drivers::map2d {

using core::ErrorCode;

namespace {

constexpr double kPi = std::numbers::pi;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

void split(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
}

// A message name: an upper-case letter, then upper-case letters, digits or '_'.
bool is_message_name(std::string_view t) {
  if (t.empty() || t.size() > 32 || t[0] < 'A' || t[0] > 'Z') return false;
  return std::all_of(t.begin(), t.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

// CARMEN's carmen_laser_get_angle_increment() for an FLASER of n beams over 180 deg.
double flaser_angle_step(std::size_t n) {
  if (n == 180 || n == 181) return kPi / 180.0;
  if (n == 360 || n == 361) return kPi / 360.0;
  if (n == 400 || n == 401) return kPi / 720.0;
  return n > 1 ? kPi / static_cast<double>(n - 1) : 0.0;
}

// Reads the tokens of one line in order; the first failure is kept as the line's error.
class Fields {
 public:
  Fields(const std::vector<std::string_view>& tokens, std::string_view message)
      : tokens_(tokens), message_(message) {}

  std::size_t remaining() const { return tokens_.size() - at_; }
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  void fail(std::string reason) {
    if (error_.empty()) error_ = std::string(message_) + ": " + std::move(reason);
  }

  double number(const char* what) {
    if (!ok()) return 0.0;
    if (at_ >= tokens_.size()) {
      fail(std::string("line ends before ") + what);
      return 0.0;
    }
    const std::string_view t = tokens_[at_++];
    double v = 0.0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v)) {
      fail(std::string(what) + " '" + std::string(t.substr(0, 40)) + "' is not a finite number");
      return 0.0;
    }
    return v;
  }

  // A count of items that must all still be on the line (each needs one token).
  std::size_t count(const char* what) {
    if (!ok()) return 0;
    if (at_ >= tokens_.size()) {
      fail(std::string("line ends before ") + what);
      return 0;
    }
    const std::string_view t = tokens_[at_++];
    std::size_t v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size()) {
      fail(std::string(what) + " '" + std::string(t.substr(0, 40)) +
           "' is not a non-negative integer");
      return 0;
    }
    if (v > remaining()) {
      fail(std::string(what) + " " + std::to_string(v) + " but only " +
           std::to_string(remaining()) + " fields follow");
      return 0;
    }
    return v;
  }

  void ranges(std::size_t n, std::vector<float>& out) {
    out.clear();
    if (!ok()) return;
    out.reserve(n);
    for (std::size_t i = 0; i < n && ok(); ++i) {
      const double r = number("a range");
      if (ok() && std::fabs(r) > static_cast<double>(std::numeric_limits<float>::max())) {
        fail("range " + std::to_string(i) + " is out of range");
      }
      if (ok()) out.push_back(static_cast<float>(r));
    }
    if (!ok()) out.clear();
  }

  void skip(std::size_t n, const char* what) {
    if (!ok()) return;
    if (n > remaining()) {
      fail(std::string("line ends before ") + what);
      return;
    }
    at_ += n;
  }

  core::map2d::Pose2 pose(const char* what) {
    core::map2d::Pose2 p;
    p.x = number(what);
    p.y = number(what);
    p.yaw = number(what);
    return p;
  }

  // After the timestamp: "host logger_timestamp" or nothing (older logs); anything else is a
  // wrong field count.
  void tail() {
    if (!ok()) return;
    if (remaining() == 2) {
      ++at_;
      number("the logger timestamp");
    } else if (remaining() != 0) {
      fail(std::to_string(tokens_.size()) + " fields is not what the message's counts say");
    }
  }

 private:
  const std::vector<std::string_view>& tokens_;
  std::string_view message_;
  std::size_t at_ = 1;  // after the message name
  std::string error_;
};

void parse_flaser(Fields& f, CarmenLaser& l) {
  l.type = CarmenLaserType::kFlaser;
  const std::size_t n = f.count("the beam count");
  f.ranges(n, l.ranges);
  l.start_angle_rad = -kPi / 2.0;
  l.angle_step_rad = flaser_angle_step(n);
  l.max_range_m = kFlaserNoReturnM;
  l.laser_pose = f.pose("the laser pose");
  l.odom_pose = f.pose("the odometry pose");
  l.time_s = f.number("the timestamp");
  f.tail();
}

void parse_robotlaser1(Fields& f, CarmenLaser& l) {
  l.type = CarmenLaserType::kRobotLaser1;
  f.number("the laser type");
  l.start_angle_rad = f.number("the start angle");
  f.number("the field of view");
  l.angle_step_rad = f.number("the angular resolution");
  l.max_range_m = f.number("the maximum range");
  f.number("the accuracy");
  f.number("the remission mode");
  const std::size_t n = f.count("the beam count");
  f.ranges(n, l.ranges);
  const std::size_t m = f.count("the remission count");
  f.skip(m, "the remissions");
  l.laser_pose = f.pose("the laser pose");
  l.odom_pose = f.pose("the robot pose");
  for (const char* what :
       {"tv", "rv", "the forward safety distance", "the side safety distance", "the turn axis"}) {
    f.number(what);
  }
  l.time_s = f.number("the timestamp");
  f.tail();
}

void parse_odom(Fields& f, CarmenOdom& o) {
  o.pose = f.pose("the pose");
  o.tv_m_s = f.number("tv");
  o.rv_rad_s = f.number("rv");
  o.accel_m_s2 = f.number("the acceleration");
  o.time_s = f.number("the timestamp");
  f.tail();
}

}  // namespace

core::Expected<CarmenLog> parse_carmen_log(std::string_view text,
                                           const std::string& name_for_errors) {
  CarmenLog log;
  std::vector<std::string_view> tokens;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    const std::size_t number = ++log.lines;

    split(line, tokens);
    if (tokens.empty()) continue;
    const std::string_view name = tokens[0];
    std::string error;
    if (name[0] == '#') {
      ++log.comments;
      continue;
    }
    if (name == "PARAM") {
      ++log.params;
      continue;
    }
    if (name == "FLASER" || name == "ROBOTLASER1") {
      CarmenLaser l;
      l.line = number;
      Fields f(tokens, name);
      if (name == "FLASER") {
        parse_flaser(f, l);
      } else {
        parse_robotlaser1(f, l);
      }
      if (f.ok() && !(l.max_range_m > 0.0)) f.fail("the maximum range is not positive");
      if (f.ok()) {
        log.lasers.push_back(std::move(l));
        continue;
      }
      error = f.error();
    } else if (name == "ODOM") {
      CarmenOdom o;
      o.line = number;
      Fields f(tokens, name);
      parse_odom(f, o);
      if (f.ok()) {
        log.odometry.push_back(o);
        continue;
      }
      error = f.error();
    } else if (is_message_name(name)) {
      ++log.unknown_messages;
      continue;
    } else {
      error = "'" + std::string(name.substr(0, 40)) + "' is not a CARMEN message name";
    }
    ++log.skipped_lines;
    if (log.first_error.empty()) {
      log.first_error = name_for_errors + ":" + std::to_string(number) + ": " + error;
    }
  }
  return log;
}

bool is_gzip(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
         static_cast<unsigned char>(bytes[1]) == 0x8b;
}

core::Expected<std::string> gunzip(std::string_view bytes, const std::string& name_for_errors,
                                   std::size_t max_bytes) {
  auto fail = [&](const std::string& why) {
    return core::make_error(ErrorCode::kParse, name_for_errors + ": " + why);
  };
  if (!is_gzip(bytes)) return fail("not gzip data (no 1f 8b magic)");

  z_stream zs{};
  // inflateInit2() is a macro with an old-style cast; this is what it expands to.
  if (inflateInit2_(&zs, 16 + MAX_WBITS, ZLIB_VERSION, static_cast<int>(sizeof(z_stream))) !=
      Z_OK) {
    return fail("cannot initialise zlib");
  }
  const std::unique_ptr<z_stream, int (*)(z_stream*)> guard(&zs, inflateEnd);

  std::string out;
  std::size_t used = 0;
  std::size_t in_at = 0;  // bytes of input consumed
  constexpr std::size_t kChunk = 256 * 1024;
  for (;;) {
    const std::size_t in_left = bytes.size() - in_at;
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data() + in_at));
    zs.avail_in = static_cast<uInt>(std::min<std::size_t>(in_left, 1u << 30));
    const uInt avail_in_before = zs.avail_in;
    if (out.size() - used < kChunk) out.resize(used + kChunk);
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + used);
    zs.avail_out = static_cast<uInt>(out.size() - used);
    const uInt avail_out_before = zs.avail_out;
    const int ret = inflate(&zs, Z_NO_FLUSH);
    in_at += avail_in_before - zs.avail_in;
    used += avail_out_before - zs.avail_out;
    if (used > max_bytes) {
      return fail("inflates to more than " + std::to_string(max_bytes) + " bytes");
    }
    if (ret == Z_STREAM_END) {
      // Another member follows: go on; anything else after the last member is ignored.
      if (is_gzip(bytes.substr(in_at))) {
        if (inflateReset(&zs) != Z_OK) return fail("cannot reset zlib");
        continue;
      }
      break;
    }
    const bool progress = avail_in_before != zs.avail_in || avail_out_before != zs.avail_out;
    if ((ret == Z_OK || ret == Z_BUF_ERROR) && progress) continue;
    if ((ret == Z_OK || ret == Z_BUF_ERROR) && in_at >= bytes.size()) {
      return fail("truncated gzip data (the stream ends after " + std::to_string(used) +
                  " bytes of text)");
    }
    return fail(std::string("corrupt gzip data (") + (zs.msg != nullptr ? zs.msg : "zlib error") +
                ") after " + std::to_string(used) + " bytes of text");
  }
  out.resize(used);
  return out;
}

core::Expected<CarmenLog> read_carmen_log(const std::string& path) {
  auto bytes = read_file(path);
  if (!bytes) return tl::unexpected(bytes.error());
  if (!is_gzip(*bytes)) return parse_carmen_log(*bytes, path);
  auto text = gunzip(*bytes, path);
  if (!text) return tl::unexpected(text.error());
  bytes->clear();
  bytes->shrink_to_fit();
  return parse_carmen_log(*text, path);
}

core::map2d::Scan2 to_scan2(const CarmenLaser& laser, const CarmenScanConfig& config,
                            std::uint64_t index) {
  core::map2d::Scan2 scan;
  scan.index = index;
  const double ns = std::round(laser.time_s * 1e9);
  constexpr double kMaxNs = 9.2e18;  // inside the int64 range
  scan.time = core::mono_from_ns(
      static_cast<std::int64_t>(std::isfinite(ns) ? std::clamp(ns, -kMaxNs, kMaxNs) : 0.0));
  scan.odometry = laser.laser_pose;
  // Compared as floats, as the ranges are kept: "81.83" in the log is the very float 81.83f.
  const auto as_float = [](double v) {
    constexpr double kMax = static_cast<double>(std::numeric_limits<float>::max());
    return static_cast<float>(std::clamp(v, -kMax, kMax));
  };
  const float lo = as_float(config.min_range_m);
  const float hi = as_float(std::min(config.max_range_m, laser.max_range_m));
  const double s_r2 = config.sigma_range_m * config.sigma_range_m;
  const double s_b2 = config.sigma_bearing_rad * config.sigma_bearing_rad;
  scan.points.reserve(laser.ranges.size());
  for (std::size_t i = 0; i < laser.ranges.size(); ++i) {
    const float r = laser.ranges[i];
    if (!(r >= lo && r < hi)) continue;  // also drops NaN
    const double a = laser.start_angle_rad + static_cast<double>(i) * laser.angle_step_rad;
    const double range = static_cast<double>(r);
    const Eigen::Vector2d u(std::cos(a), std::sin(a));
    const Eigen::Vector2d v(-u.y(), u.x());
    core::map2d::ScanPoint2 p;
    p.p = range * u;
    p.cov = s_r2 * u * u.transpose() + range * range * s_b2 * v * v.transpose();
    p.bearing = std::atan2(p.p.y(), p.p.x());
    if (!std::isfinite(p.bearing) || !p.p.allFinite()) continue;
    scan.points.push_back(p);
  }
  const auto by_bearing = [](const core::map2d::ScanPoint2& a, const core::map2d::ScanPoint2& b) {
    return a.bearing < b.bearing;
  };
  if (!std::is_sorted(scan.points.begin(), scan.points.end(), by_bearing)) {
    std::stable_sort(scan.points.begin(), scan.points.end(), by_bearing);
  }
  return scan;
}

}  // namespace yawscan::drivers::map2d
