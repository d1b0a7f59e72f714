// libFuzzer target: the line map JSON parser on arbitrary text. It refuses with a message naming
// the input, or returns a map that writes back and re-parses to the very same map, meta and text;
// that map then renders (SVG, and a PNG capped at 64 px) with the path's first scan as overlay.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "yawscan/drivers/map2d/line_map_files.hpp"

using namespace yawscan;
using namespace yawscan::drivers::map2d;

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

// Bit-equal (the parser gives the one NaN for null, so NaNs compare equal too).
bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same(const core::map2d::Pose2& a, const core::map2d::Pose2& b) {
  return same(a.x, b.x) && same(a.y, b.y) && same(a.yaw, b.yaw);
}

template <class M>
bool same(const M& a, const M& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!same(a.data()[i], b.data()[i])) return false;
  return true;
}

void check_same(const LineMapFile& a, const LineMapFile& b) {
  check(a.map.features.size() == b.map.features.size() && a.map.path.size() == b.map.path.size());
  for (std::size_t i = 0; i < a.map.features.size(); ++i) {
    const auto &x = a.map.features[i], &y = b.map.features[i];
    check(x.id == y.id && same(x.frame, y.frame) && same(x.s0, y.s0) && same(x.s1, y.s1) &&
          same(x.cov, y.cov) && x.observations == y.observations);
  }
  for (std::size_t i = 0; i < a.map.path.size(); ++i) {
    const auto &x = a.map.path[i], &y = b.map.path[i];
    check(x.scan == y.scan && x.time == y.time && same(x.estimate, y.estimate) &&
          same(x.odometry, y.odometry) && same(x.cov, y.cov));
  }
  check(a.map.observations == b.map.observations && a.map.matched == b.map.matched &&
        a.map.added == b.map.added && a.map.rejected == b.map.rejected &&
        a.map.replaced == b.map.replaced);
  check(a.meta.source == b.meta.source && a.meta.virtual_scan == b.meta.virtual_scan &&
        same(a.meta.duration_s, b.meta.duration_s) && a.meta.scans == b.meta.scans &&
        a.meta.notes == b.meta.notes);
}

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1))
    ++n;
  return n;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto file = parse_line_map_json(text, "fuzz.json");
  if (!file) {
    check(file.error().code == core::ErrorCode::kParse &&
          file.error().message.rfind("fuzz.json: ", 0) == 0);
    return 0;
  }
  const std::string again = line_map_json(file->map, file->meta);
  const auto back = parse_line_map_json(again, "again.json");
  check(back.has_value());
  check_same(*file, *back);
  check(line_map_json(back->map, back->meta) == again);

  std::vector<core::map2d::Scan2> overlay;
  if (!file->map.path.empty()) {
    core::map2d::Scan2 s;
    s.index = file->map.path.front().scan;
    for (const auto& f : file->map.features) {
      core::map2d::ScanPoint2 p;
      p.p = {f.s0, f.s1};
      s.points.push_back(p);
    }
    overlay.push_back(s);
  }
  RenderOptions options;
  options.max_px = 64;
  const std::string svg = line_map_svg(file->map, overlay, options);
  check(count(svg, "<line ") <= file->map.features.size());
  const RenderSize px = line_map_render_size(file->map, overlay, options);
  check(px.width >= 16 && px.width <= 64 && px.height >= 16 && px.height <= 64);
  check(!line_map_png(file->map, overlay, options).empty());
  return 0;
}
