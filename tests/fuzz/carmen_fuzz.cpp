// libFuzzer target: the CARMEN log reader on arbitrary text. Parsing never fails; the line counts
// add up, a skipped line leaves its error, every record kept holds finite values and the beams its
// count promised, and to_scan2 gives finite, bearing-sorted points inside the range window. Input
// starting with the gzip magic also goes through gunzip (capped at 1 MiB) and its text is parsed.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "yawscan/drivers/map2d/carmen_log.hpp"

using namespace yawscan;
using namespace yawscan::drivers::map2d;

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

bool finite(const core::map2d::Pose2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw);
}

void check_scan(const CarmenLaser& l, std::uint64_t index) {
  const CarmenScanConfig config;
  const core::map2d::Scan2 s = to_scan2(l, config, index);
  check(s.index == index && s.points.size() <= l.ranges.size());
  const double hi = std::min(config.max_range_m, l.max_range_m);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const auto& p = s.points[i];
    check(p.p.allFinite() && p.cov.allFinite() && std::isfinite(p.bearing));
    check(p.cov(0, 0) >= 0.0 && p.cov(1, 1) >= 0.0 && std::fabs(p.cov(0, 1) - p.cov(1, 0)) < 1e-9);
    const double r = p.p.norm();
    check(r >= config.min_range_m * 0.999 && r < hi * 1.001 + 1e-6);
    if (i > 0) check(s.points[i - 1].bearing <= p.bearing);
  }
}

void check_log(std::string_view text) {
  const auto log = parse_carmen_log(text, "fuzz.log");
  check(log.has_value());
  const std::size_t newlines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  check(log->lines <= newlines + 1);
  check(log->comments + log->params + log->unknown_messages + log->skipped_lines +
            log->lasers.size() + log->odometry.size() <=
        log->lines);
  check((log->skipped_lines == 0) == log->first_error.empty());
  if (!log->first_error.empty()) check(log->first_error.rfind("fuzz.log:", 0) == 0);
  std::uint64_t index = 0;
  for (const CarmenLaser& l : log->lasers) {
    check(l.line >= 1 && l.line <= log->lines);
    check(std::isfinite(l.time_s) && std::isfinite(l.start_angle_rad) &&
          std::isfinite(l.angle_step_rad) && l.max_range_m > 0.0 && finite(l.laser_pose) &&
          finite(l.odom_pose));
    for (float r : l.ranges) check(std::isfinite(r));
    check_scan(l, index++);
  }
  for (const CarmenOdom& o : log->odometry) {
    check(o.line >= 1 && o.line <= log->lines);
    check(std::isfinite(o.time_s) && finite(o.pose) && std::isfinite(o.tv_m_s) &&
          std::isfinite(o.rv_rad_s) && std::isfinite(o.accel_m_s2));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  check_log(bytes);
  if (is_gzip(bytes)) {
    constexpr std::size_t kCap = std::size_t{1} << 20;
    const auto text = gunzip(bytes, "fuzz.gz", kCap);
    if (text) {
      check(text->size() <= kCap);
      check_log(*text);
    } else {
      check(text.error().code == core::ErrorCode::kParse &&
            text.error().message.rfind("fuzz.gz: ", 0) == 0);
    }
  }
  return 0;
}
