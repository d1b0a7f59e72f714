// The 2D line map on disk (see header).
#include "yawscan/drivers/map2d/line_map_files.hpp"
#include "yawscan/drivers/png_image.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <system_error>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "yawscan/drivers/file_io.hpp"

namespace yawscan::drivers::map2d {

using core::ErrorCode;
using core::map2d::LineMap;
using core::map2d::MapFeature;
using core::map2d::PathPose;
using core::map2d::Pose2;
using core::map2d::Scan2;
using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// JSON writing

void put_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  if (v == 0.0 && std::signbit(v)) {
    out += "-0.0";  // "-0" would read back as the integer 0
    return;
  }
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip
  out.append(buf, r.ptr);
}

template <class Int>
void put_int(std::string& out, Int v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void put_string(std::string& out, const std::string& s) {
  out += json(s).dump(-1, ' ', false, json::error_handler_t::replace);
}

void put_key(std::string& out, const char* key) {
  out += '"';
  out += key;
  out += "\": ";
}

void put_pose(std::string& out, const Pose2& p) {
  out += "{\"x\": ";
  put_number(out, p.x);
  out += ", \"y\": ";
  put_number(out, p.y);
  out += ", \"yaw\": ";
  put_number(out, p.yaw);
  out += '}';
}

template <class Matrix>
void put_matrix(std::string& out, const Matrix& m) {  // row-major
  out += '[';
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (r != 0 || c != 0) out += ", ";
      put_number(out, m(r, c));
    }
  }
  out += ']';
}

void put_point(std::string& out, const Eigen::Vector2d& p) {
  out += '[';
  put_number(out, p.x());
  out += ", ";
  put_number(out, p.y());
  out += ']';
}

// ---------------------------------------------------------------------------------------------
// JSON reading: every accessor names the key's path; the first failure is kept.

class Reader {
 public:
  explicit Reader(const std::string& name) : name_(name) {}

  bool ok() const { return error_.empty(); }
  core::Error error() const { return {ErrorCode::kParse, error_}; }

  bool fail(const std::string& path, const std::string& reason) {
    if (error_.empty()) error_ = name_ + ": " + path + ": " + reason;
    return false;
  }

  // The member `key` of `object` at `path`; nullptr (and an error) when it is missing.
  const json* member(const json& object, const std::string& path, const char* key) {
    const auto it = object.find(key);
    if (it == object.end()) {
      fail(join(path, key), "missing");
      return nullptr;
    }
    return &*it;
  }

  const json* object(const json& parent, const std::string& path, const char* key) {
    const json* j = member(parent, path, key);
    if (j != nullptr && !j->is_object()) {
      fail(join(path, key), std::string("is ") + j->type_name() + ", expected an object");
      return nullptr;
    }
    return j;
  }

  const json* array(const json& parent, const std::string& path, const char* key,
                    std::size_t size = 0) {
    const json* j = member(parent, path, key);
    if (j == nullptr) return nullptr;
    if (!j->is_array()) {
      fail(join(path, key), std::string("is ") + j->type_name() + ", expected an array");
      return nullptr;
    }
    if (size != 0 && j->size() != size) {
      fail(join(path, key),
           "has " + std::to_string(j->size()) + " elements, expected " + std::to_string(size));
      return nullptr;
    }
    return j;
  }

  // A number; null reads as NaN (what line_map_json writes for NaN and infinities).
  bool number(const json& j, const std::string& path, double& out) {
    if (j.is_null()) {
      out = kNaN;
      return true;
    }
    if (!j.is_number())
      return fail(path, std::string("is ") + j.type_name() + ", expected a number");
    out = j.get<double>();
    if (!std::isfinite(out)) return fail(path, "is out of range");
    return true;
  }

  bool number(const json& parent, const std::string& path, const char* key, double& out) {
    const json* j = member(parent, path, key);
    return j != nullptr && number(*j, join(path, key), out);
  }

  bool count(const json& parent, const std::string& path, const char* key, std::uint64_t& out,
             std::uint64_t max = std::numeric_limits<std::uint64_t>::max()) {
    const json* j = member(parent, path, key);
    if (j == nullptr) return false;
    if (!j->is_number_integer()) {
      return fail(join(path, key), std::string("is ") + j->type_name() + ", expected an integer");
    }
    if (!j->is_number_unsigned()) return fail(join(path, key), "is negative");
    out = j->get<std::uint64_t>();
    if (out > max) return fail(join(path, key), "is larger than " + std::to_string(max));
    return true;
  }

  bool int64(const json& parent, const std::string& path, const char* key, std::int64_t& out) {
    const json* j = member(parent, path, key);
    if (j == nullptr) return false;
    if (!j->is_number_integer()) {
      return fail(join(path, key), std::string("is ") + j->type_name() + ", expected an integer");
    }
    if (j->is_number_unsigned() &&
        j->get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      return fail(join(path, key), "is out of the int64 range");
    }
    out = j->get<std::int64_t>();
    return true;
  }

  bool string(const json& parent, const std::string& path, const char* key, std::string& out) {
    const json* j = member(parent, path, key);
    if (j == nullptr) return false;
    if (!j->is_string()) {
      return fail(join(path, key), std::string("is ") + j->type_name() + ", expected a string");
    }
    out = j->get<std::string>();
    return true;
  }

  bool pose(const json& parent, const std::string& path, const char* key, Pose2& out) {
    const json* j = object(parent, path, key);
    if (j == nullptr) return false;
    const std::string p = join(path, key);
    return number(*j, p, "x", out.x) && number(*j, p, "y", out.y) && number(*j, p, "yaw", out.yaw);
  }

  template <class Matrix>
  bool matrix(const json& parent, const std::string& path, const char* key, Matrix& out) {
    const auto n = static_cast<std::size_t>(out.rows() * out.cols());
    const json* j = array(parent, path, key, n);
    if (j == nullptr) return false;
    const std::string p = join(path, key);
    for (std::size_t i = 0; i < n; ++i) {
      const auto r = static_cast<Eigen::Index>(i) / out.cols();
      const auto c = static_cast<Eigen::Index>(i) % out.cols();
      if (!number((*j)[i], p + "[" + std::to_string(i) + "]", out(r, c))) return false;
    }
    return true;
  }

  static std::string join(const std::string& path, const char* key) {
    return path.empty() ? std::string(key) : path + "." + key;
  }

 private:
  const std::string& name_;
  std::string error_;
};

bool read_feature(Reader& rd, const json& j, const std::string& path, MapFeature& f) {
  if (!j.is_object())
    return rd.fail(path, std::string("is ") + j.type_name() + ", expected an object");
  std::uint64_t id = 0, observations = 0;
  if (!rd.count(j, path, "id", id, std::numeric_limits<std::uint32_t>::max())) return false;
  f.id = static_cast<std::uint32_t>(id);
  if (!rd.pose(j, path, "frame", f.frame) || !rd.number(j, path, "s0", f.s0) ||
      !rd.number(j, path, "s1", f.s1) || !rd.matrix(j, path, "cov", f.cov) ||
      !rd.count(j, path, "observations", observations,
                static_cast<std::uint64_t>(std::numeric_limits<int>::max()))) {
    return false;
  }
  f.observations = static_cast<int>(observations);
  return true;
}

bool read_path_pose(Reader& rd, const json& j, const std::string& path, PathPose& p) {
  if (!j.is_object())
    return rd.fail(path, std::string("is ") + j.type_name() + ", expected an object");
  std::int64_t ns = 0;
  if (!rd.count(j, path, "scan", p.scan) || !rd.int64(j, path, "time_ns", ns)) return false;
  p.time = core::mono_from_ns(ns);
  return rd.pose(j, path, "estimate", p.estimate) && rd.pose(j, path, "odometry", p.odometry) &&
         rd.matrix(j, path, "cov", p.cov);
}

bool read_meta(Reader& rd, const json& root, LineMapMeta& meta) {
  const auto it = root.find("meta");
  if (it == root.end()) return true;  // optional
  if (!it->is_object())
    return rd.fail("meta", std::string("is ") + it->type_name() + ", expected an object");
  const json& m = *it;
  const auto has = [&](const char* key) { return m.find(key) != m.end(); };
  if (has("source") && !rd.string(m, "meta", "source", meta.source)) return false;
  if (has("virtual_scan") && !rd.string(m, "meta", "virtual_scan", meta.virtual_scan)) return false;
  if (has("duration_s") && !rd.number(m, "meta", "duration_s", meta.duration_s)) return false;
  if (has("scans") && !rd.count(m, "meta", "scans", meta.scans)) return false;
  if (!has("notes")) return true;
  const json* notes = rd.array(m, "meta", "notes");
  if (notes == nullptr) return false;
  for (std::size_t i = 0; i < notes->size(); ++i) {
    const json& n = (*notes)[i];
    if (!n.is_array() || n.size() != 2 || !n[0].is_string() || !n[1].is_string()) {
      return rd.fail("meta.notes[" + std::to_string(i) + "]", "expected [\"key\", \"value\"]");
    }
    meta.notes.emplace_back(n[0].get<std::string>(), n[1].get<std::string>());
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// The drawing, in world coordinates first, then mapped to pixels.

constexpr double kFarM = 1e7;  // points farther out than this are not drawn

bool drawable(const Eigen::Vector2d& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::fabs(p.x()) < kFarM &&
         std::fabs(p.y()) < kFarM;
}

struct Segment {
  Eigen::Vector2d a, b;
};

struct Scene {
  std::vector<Segment> segments;
  std::vector<Eigen::Vector2d> estimate, odometry, points;
  double min_x = 0.0, max_y = 0.0;
  double scale = 1.0;  // px per m
  int width = 16, height = 16;
  double bar_m = 1.0;
  double line_width_px = 2.0;

  Eigen::Vector2d px(const Eigen::Vector2d& w) const {
    return {(w.x() - min_x) * scale, (max_y - w.y()) * scale};
  }
};

Scene make_scene(const LineMap& map, std::span<const Scan2> overlay, const RenderOptions& o) {
  Scene s;
  for (const MapFeature& f : map.features) {
    const Eigen::Vector2d a = f.end0(), b = f.end1();
    if (drawable(a) && drawable(b)) s.segments.push_back({a, b});
  }
  if (o.show_path) {
    for (const PathPose& p : map.path)
      if (drawable(p.estimate.t())) s.estimate.push_back(p.estimate.t());
  }
  if (o.show_odometry) {
    for (const PathPose& p : map.path)
      if (drawable(p.odometry.t())) s.odometry.push_back(p.odometry.t());
  }
  if (o.show_scans && !overlay.empty()) {
    std::unordered_map<std::uint64_t, Pose2> at;
    for (const PathPose& p : map.path) at.emplace(p.scan, p.estimate);
    for (const Scan2& scan : overlay) {
      const auto it = at.find(scan.index);
      if (it == at.end()) continue;
      for (const auto& pt : scan.points) {
        const Eigen::Vector2d w = it->second.apply(pt.p);
        if (drawable(w)) s.points.push_back(w);
      }
    }
  }

  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  const auto grow = [&](const Eigen::Vector2d& p) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  };
  for (const Segment& g : s.segments) {
    grow(g.a);
    grow(g.b);
  }
  for (const auto* v : {&s.estimate, &s.odometry, &s.points})
    for (const auto& p : *v) grow(p);
  if (!(x0 <= x1)) x0 = x1 = y0 = y1 = 0.0;  // nothing to draw
  // At least 1 m each way, then the margin.
  const double margin =
      std::isfinite(o.margin_m) && o.margin_m >= 0.0 ? std::min(o.margin_m, kFarM) : 1.0;
  const auto widen = [](double& lo, double& hi) {
    if (hi - lo < 1.0) {
      const double c = 0.5 * (lo + hi);
      lo = c - 0.5;
      hi = c + 0.5;
    }
  };
  widen(x0, x1);
  widen(y0, y1);
  x0 -= margin;
  x1 += margin;
  y0 -= margin;
  y1 += margin;

  const int max_px = std::clamp(o.max_px, 16, 16384);
  double scale = std::isfinite(o.px_per_m) && o.px_per_m > 0.0 ? o.px_per_m : 50.0;
  if (std::max(x1 - x0, y1 - y0) * scale > max_px) scale = max_px / std::max(x1 - x0, y1 - y0);
  // Small maps: at least 16 px each way, the drawing centred.
  const auto at_least = [&](double& lo, double& hi) {
    const double need = 16.0 / scale;
    if (hi - lo < need) {
      const double c = 0.5 * (lo + hi);
      lo = c - 0.5 * need;
      hi = c + 0.5 * need;
    }
  };
  at_least(x0, x1);
  at_least(y0, y1);
  s.scale = scale;
  const double w_m = x1 - x0, h_m = y1 - y0;
  s.width = std::clamp(static_cast<int>(std::ceil(w_m * scale - 1e-9)), 16, max_px);
  s.height = std::clamp(static_cast<int>(std::ceil(h_m * scale - 1e-9)), 16, max_px);
  s.min_x = x0;
  s.max_y = y1;
  for (double bar : {1.0, 5.0, 10.0, 50.0, 100.0, 500.0, 1000.0, 5000.0, 10000.0}) {
    if (bar <= 0.25 * w_m) s.bar_m = bar;
  }
  s.line_width_px = std::isfinite(o.line_width_px) ? std::clamp(o.line_width_px, 0.5, 20.0) : 2.0;
  return s;
}

// The scale bar's corners in pixels: the bar from (left, y) to (right, y), ticks up from y.
struct Bar {
  double left, right, y;
};
Bar scale_bar(const Scene& s) {
  const double left = 12.0, y = s.height - 12.0;
  return {left, left + s.bar_m * s.scale, y};
}

std::string bar_label(const Scene& s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f m", s.bar_m);
  return buf;
}

// ---------------------------------------------------------------------------------------------
// SVG

void put_px(std::string& out, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  out += buf;
}

void put_attr(std::string& out, const char* name, double v) {
  out += ' ';
  out += name;
  out += "=\"";
  put_px(out, v);
  out += '"';
}

void put_polyline(std::string& out, const Scene& s, const std::vector<Eigen::Vector2d>& pts,
                  const char* style) {
  if (pts.size() < 2) return;
  out += "<polyline points=\"";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d p = s.px(pts[i]);
    if (i != 0) out += ' ';
    put_px(out, p.x());
    out += ',';
    put_px(out, p.y());
  }
  out += "\" ";
  out += style;
  out += "/>\n";
}

// ---------------------------------------------------------------------------------------------
// The raster

struct Rgb {
  std::uint8_t r, g, b;
};
constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kBlue{31, 95, 208};
constexpr Rgb kGrey{140, 140, 140};
constexpr Rgb kLightRed{244, 150, 150};
constexpr Rgb kGreen{0, 160, 0};
constexpr Rgb kRed{210, 0, 0};

// 3x5 glyphs for the scale bar's label, one row per 3 bits (msb left).
constexpr std::array<std::array<std::uint8_t, 5>, 11> kGlyphs{{
    {7, 5, 5, 5, 7},  // 0
    {2, 6, 2, 2, 7},  // 1
    {7, 1, 7, 4, 7},  // 2
    {7, 1, 7, 1, 7},  // 3
    {5, 5, 7, 1, 1},  // 4
    {7, 4, 7, 1, 7},  // 5
    {7, 4, 7, 5, 7},  // 6
    {7, 1, 1, 1, 1},  // 7
    {7, 5, 7, 5, 7},  // 8
    {7, 5, 7, 1, 7},  // 9
    {0, 0, 7, 7, 5},  // m
}};

class Canvas {
 public:
  Canvas(int width, int height)
      : w_(width),
        h_(height),
        rgb_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3, 255) {}

  int width() const { return w_; }
  int height() const { return h_; }
  std::span<const std::uint8_t> pixels() const { return rgb_; }
  std::uint8_t* row(int y) {
    return rgb_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) * 3;
  }

  void set(long x, long y, Rgb c) {
    if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
    std::uint8_t* p = row(static_cast<int>(y)) + x * 3;
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }

  // A k x k square with its top-left corner (k-1)/2 up and left of (x, y).
  void stamp(long x, long y, int k, Rgb c) {
    const long lo = -(k - 1) / 2;
    for (long dy = lo; dy < lo + k; ++dy)
      for (long dx = lo; dx < lo + k; ++dx) set(x + dx, y + dy, c);
  }

  // Bresenham with a square pen of k pixels; dashes of `on` drawn, `off` skipped pixels.
  void line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, int k, Rgb c, int on = 0,
            int off = 0) {
    long x = to_px(a.x()), y = to_px(a.y());
    const long x_end = to_px(b.x()), y_end = to_px(b.y());
    const long dx = std::labs(x_end - x), dy = -std::labs(y_end - y);
    const long sx = x < x_end ? 1 : -1, sy = y < y_end ? 1 : -1;
    long err = dx + dy;
    for (long step = 0;; ++step) {
      if (on <= 0 || step % (on + off) < on) stamp(x, y, k, c);
      if (x == x_end && y == y_end) break;
      const long e2 = 2 * err;
      if (e2 >= dy) {
        err += dy;
        x += sx;
      }
      if (e2 <= dx) {
        err += dx;
        y += sy;
      }
    }
  }

  void disc(const Eigen::Vector2d& centre, double radius, Rgb c) {
    const long r = static_cast<long>(std::ceil(radius));
    const long cx = to_px(centre.x()), cy = to_px(centre.y());
    for (long dy = -r; dy <= r; ++dy)
      for (long dx = -r; dx <= r; ++dx)
        if (static_cast<double>(dx * dx + dy * dy) <= radius * radius + 0.5)
          set(cx + dx, cy + dy, c);
  }

  void text(double left, double top, const std::string& s, int size, Rgb c) {
    long x = to_px(left);
    const long y = to_px(top);
    for (char ch : s) {
      const int g = ch >= '0' && ch <= '9' ? ch - '0' : ch == 'm' ? 10 : -1;
      if (g >= 0) {
        for (int r = 0; r < 5; ++r)
          for (int col = 0; col < 3; ++col)
            if ((kGlyphs[static_cast<std::size_t>(g)][static_cast<std::size_t>(r)] >> (2 - col)) &
                1)
              for (int yy = 0; yy < size; ++yy)
                for (int xx = 0; xx < size; ++xx) set(x + col * size + xx, y + r * size + yy, c);
      }
      x += 4 * size;
    }
  }

  const std::vector<std::uint8_t>& rgb() const { return rgb_; }

 private:
  // Pixel centres at integer coordinates; clamped so that nothing overflows (drawn points lie
  // inside the image anyway).
  static long to_px(double v) { return std::lround(std::clamp(v, -1e6, 1e6)); }

  int w_, h_;
  std::vector<std::uint8_t> rgb_;
};

std::vector<std::uint8_t> encode_png(Canvas& canvas) {
  return drivers::encode_png_rgb(canvas.width(), canvas.height(), canvas.pixels());
}

}  // namespace

std::string line_map_json(const LineMap& map, const LineMapMeta& meta) {
  std::string out;
  out.reserve(512 + map.features.size() * 400 + map.path.size() * 420);
  out += "{\n  \"format\": ";
  put_string(out, std::string(kLineMapFormat));
  out += ",\n  \"version\": ";
  put_int(out, kLineMapVersion);
  out += ",\n  \"meta\": {\"source\": ";
  put_string(out, meta.source);
  out += ", \"virtual_scan\": ";
  put_string(out, meta.virtual_scan);
  out += ", \"duration_s\": ";
  put_number(out, meta.duration_s);
  out += ", \"scans\": ";
  put_int(out, meta.scans);
  out += ", \"notes\": [";
  for (std::size_t i = 0; i < meta.notes.size(); ++i) {
    out += i == 0 ? "[" : ", [";
    put_string(out, meta.notes[i].first);
    out += ", ";
    put_string(out, meta.notes[i].second);
    out += ']';
  }
  out += "]},\n  \"counts\": {\"features\": ";
  put_int(out, map.features.size());
  out += ", \"path\": ";
  put_int(out, map.path.size());
  out += ", \"observations\": ";
  put_int(out, map.observations);
  out += ", \"matched\": ";
  put_int(out, map.matched);
  out += ", \"added\": ";
  put_int(out, map.added);
  out += ", \"rejected\": ";
  put_int(out, map.rejected);
  out += ", \"replaced\": ";
  put_int(out, map.replaced);
  out += "},\n  \"features\": [";
  for (std::size_t i = 0; i < map.features.size(); ++i) {
    const MapFeature& f = map.features[i];
    out += i == 0 ? "\n    {" : ",\n    {";
    put_key(out, "id");
    put_int(out, f.id);
    out += ", ";
    put_key(out, "frame");
    put_pose(out, f.frame);
    out += ", ";
    put_key(out, "from");
    put_point(out, f.end0());
    out += ", ";
    put_key(out, "to");
    put_point(out, f.end1());
    out += ", ";
    put_key(out, "s0");
    put_number(out, f.s0);
    out += ", ";
    put_key(out, "s1");
    put_number(out, f.s1);
    out += ", ";
    put_key(out, "length");
    put_number(out, f.length());
    out += ", ";
    put_key(out, "cov");
    put_matrix(out, f.cov);
    out += ", ";
    put_key(out, "observations");
    put_int(out, f.observations);
    out += '}';
  }
  out += map.features.empty() ? "],\n  \"path\": [" : "\n  ],\n  \"path\": [";
  for (std::size_t i = 0; i < map.path.size(); ++i) {
    const PathPose& p = map.path[i];
    out += i == 0 ? "\n    {" : ",\n    {";
    put_key(out, "scan");
    put_int(out, p.scan);
    out += ", ";
    put_key(out, "time_ns");
    put_int(out, core::to_ns(p.time));
    out += ", ";
    put_key(out, "estimate");
    put_pose(out, p.estimate);
    out += ", ";
    put_key(out, "odometry");
    put_pose(out, p.odometry);
    out += ", ";
    put_key(out, "cov");
    put_matrix(out, p.cov);
    out += '}';
  }
  out += map.path.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

core::Expected<LineMapFile> parse_line_map_json(std::string_view text,
                                                const std::string& name_for_errors) {
  if (text.size() > kMaxLineMapJsonBytes) {
    return core::make_error(ErrorCode::kParse, name_for_errors + ": " +
                                                   std::to_string(text.size()) +
                                                   " bytes is more than a line map may have");
  }
  try {
    json root;
    try {
      root = json::parse(text.begin(), text.end());
    } catch (const json::exception& e) {  // parse_error, out_of_range (number overflow)
      return core::make_error(ErrorCode::kParse, name_for_errors + ": not JSON (" + e.what() + ")");
    }
    Reader rd(name_for_errors);
    if (!root.is_object()) {
      rd.fail("(top level)", std::string("is ") + root.type_name() + ", expected an object");
      return tl::unexpected(rd.error());
    }
    LineMapFile file;
    std::string format;
    std::uint64_t version = 0;
    if (!rd.string(root, "", "format", format)) return tl::unexpected(rd.error());
    if (format != kLineMapFormat) {
      rd.fail("format", "'" + format.substr(0, 60) + "' is not " + std::string(kLineMapFormat));
      return tl::unexpected(rd.error());
    }
    if (!rd.count(root, "", "version", version)) return tl::unexpected(rd.error());
    if (version != static_cast<std::uint64_t>(kLineMapVersion)) {
      rd.fail("version", std::to_string(version) + " is not supported (this build reads " +
                             std::to_string(kLineMapVersion) + ")");
      return tl::unexpected(rd.error());
    }
    if (!read_meta(rd, root, file.meta)) return tl::unexpected(rd.error());

    LineMap& map = file.map;
    const json* counts = rd.object(root, "", "counts");
    const json* features = rd.array(root, "", "features");
    const json* path = rd.array(root, "", "path");
    if (counts == nullptr || features == nullptr || path == nullptr) {
      return tl::unexpected(rd.error());
    }
    std::uint64_t n_features = 0, n_path = 0;
    if (!rd.count(*counts, "counts", "features", n_features) ||
        !rd.count(*counts, "counts", "path", n_path) ||
        !rd.count(*counts, "counts", "observations", map.observations) ||
        !rd.count(*counts, "counts", "matched", map.matched) ||
        !rd.count(*counts, "counts", "added", map.added) ||
        !rd.count(*counts, "counts", "rejected", map.rejected) ||
        (counts->contains("replaced") &&  // absent from maps written before it was counted
         !rd.count(*counts, "counts", "replaced", map.replaced))) {
      return tl::unexpected(rd.error());
    }
    if (n_features != features->size()) {
      rd.fail("counts.features", std::to_string(n_features) + " but the file has " +
                                     std::to_string(features->size()) + " features");
      return tl::unexpected(rd.error());
    }
    if (n_path != path->size()) {
      rd.fail("counts.path", std::to_string(n_path) + " but the file has " +
                                 std::to_string(path->size()) + " path poses");
      return tl::unexpected(rd.error());
    }
    map.features.resize(features->size());
    for (std::size_t i = 0; i < features->size(); ++i) {
      if (!read_feature(rd, (*features)[i], "features[" + std::to_string(i) + "]",
                        map.features[i])) {
        return tl::unexpected(rd.error());
      }
    }
    map.path.resize(path->size());
    for (std::size_t i = 0; i < path->size(); ++i) {
      if (!read_path_pose(rd, (*path)[i], "path[" + std::to_string(i) + "]", map.path[i])) {
        return tl::unexpected(rd.error());
      }
    }
    return file;
  } catch (const std::exception& e) {  // nlohmann's type errors, bad_alloc: never escape
    return core::make_error(ErrorCode::kParse, name_for_errors + ": " + e.what());
  }
}

RenderSize line_map_render_size(const LineMap& map, std::span<const Scan2> overlay,
                                const RenderOptions& options) {
  const Scene s = make_scene(map, overlay, options);
  return {s.width, s.height, s.scale};
}

std::string line_map_svg(const LineMap& map, std::span<const Scan2> overlay,
                         const RenderOptions& options) {
  const Scene s = make_scene(map, overlay, options);
  std::string out;
  out.reserve(1024 + s.segments.size() * 80 + s.points.size() * 40 +
              (s.estimate.size() + s.odometry.size()) * 16);
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"";
  put_int(out, s.width);
  out += "\" height=\"";
  put_int(out, s.height);
  out += "\" viewBox=\"0 0 ";
  put_int(out, s.width);
  out += ' ';
  put_int(out, s.height);
  out += "\">\n<title>yawscan line map: ";
  put_int(out, map.features.size());
  out += " features, ";
  put_int(out, map.path.size());
  out += " poses</title>\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";

  if (!s.points.empty()) {
    out += "<g fill=\"#f49696\" stroke=\"none\">\n";
    const std::size_t cap = std::max<std::size_t>(options.svg_max_points, 1);
    const std::size_t stride = (s.points.size() + cap - 1) / cap;
    for (std::size_t i = 0; i < s.points.size(); i += stride) {
      const Eigen::Vector2d p = s.px(s.points[i]);
      out += "<circle";
      put_attr(out, "cx", p.x());
      put_attr(out, "cy", p.y());
      out += " r=\"1.2\"/>\n";
    }
    out += "</g>\n";
  }
  put_polyline(out, s, s.odometry,
               "fill=\"none\" stroke=\"#8c8c8c\" stroke-width=\"1.5\" stroke-dasharray=\"6 4\"");
  put_polyline(out, s, s.estimate, "fill=\"none\" stroke=\"#1f5fd0\" stroke-width=\"1.5\"");

  out += "<g stroke=\"black\" stroke-linecap=\"round\" stroke-width=\"";
  put_px(out, s.line_width_px);
  out += "\">\n";
  for (const Segment& g : s.segments) {
    const Eigen::Vector2d a = s.px(g.a), b = s.px(g.b);
    out += "<line";
    put_attr(out, "x1", a.x());
    put_attr(out, "y1", a.y());
    put_attr(out, "x2", b.x());
    put_attr(out, "y2", b.y());
    out += "/>\n";
  }
  out += "</g>\n";

  if (!s.estimate.empty()) {
    const Eigen::Vector2d a = s.px(s.estimate.front()), b = s.px(s.estimate.back());
    out += "<circle";
    put_attr(out, "cx", a.x());
    put_attr(out, "cy", a.y());
    out += " r=\"5\" fill=\"#00a000\"/>\n<rect";
    put_attr(out, "x", b.x() - 4.0);
    put_attr(out, "y", b.y() - 4.0);
    out += " width=\"8\" height=\"8\" fill=\"#d20000\"/>\n";
  }

  const Bar bar = scale_bar(s);
  out += "<path d=\"M ";
  put_px(out, bar.left);
  out += ' ';
  put_px(out, bar.y - 6.0);
  out += " V ";
  put_px(out, bar.y);
  out += " H ";
  put_px(out, bar.right);
  out += " V ";
  put_px(out, bar.y - 6.0);
  out += "\" fill=\"none\" stroke=\"black\" stroke-width=\"2\"/>\n<text";
  put_attr(out, "x", bar.left + 4.0);
  put_attr(out, "y", bar.y - 8.0);
  out += " font-family=\"sans-serif\" font-size=\"12\">";
  out += bar_label(s);
  out += "</text>\n</svg>\n";
  return out;
}

std::vector<std::uint8_t> line_map_png(const LineMap& map, std::span<const Scan2> overlay,
                                       const RenderOptions& options) {
  const Scene s = make_scene(map, overlay, options);
  Canvas canvas(s.width, s.height);
  for (const auto& w : s.points)
    canvas.stamp(std::lround(s.px(w).x()), std::lround(s.px(w).y()), 2, kLightRed);
  const auto polyline = [&](const std::vector<Eigen::Vector2d>& pts, Rgb c, int on, int off) {
    for (std::size_t i = 1; i < pts.size(); ++i)
      canvas.line(s.px(pts[i - 1]), s.px(pts[i]), 1, c, on, off);
  };
  polyline(s.odometry, kGrey, 6, 4);
  polyline(s.estimate, kBlue, 0, 0);
  const int pen = std::max(1, static_cast<int>(std::lround(s.line_width_px)));
  for (const Segment& g : s.segments) canvas.line(s.px(g.a), s.px(g.b), pen, kBlack);
  if (!s.estimate.empty()) {
    canvas.disc(s.px(s.estimate.front()), 5.0, kGreen);
    const Eigen::Vector2d e = s.px(s.estimate.back());
    for (int dy = -4; dy < 4; ++dy)
      for (int dx = -4; dx < 4; ++dx)
        canvas.set(std::lround(e.x()) + dx, std::lround(e.y()) + dy, kRed);
  }
  const Bar bar = scale_bar(s);
  canvas.line({bar.left, bar.y}, {bar.right, bar.y}, 2, kBlack);
  canvas.line({bar.left, bar.y - 6.0}, {bar.left, bar.y}, 2, kBlack);
  canvas.line({bar.right, bar.y - 6.0}, {bar.right, bar.y}, 2, kBlack);
  canvas.text(bar.left + 4.0, bar.y - 18.0, bar_label(s), 2, kBlack);
  return encode_png(canvas);
}

core::Expected<std::vector<std::string>> write_line_map_files(const std::string& dir,
                                                              const LineMap& map,
                                                              std::span<const Scan2> overlay,
                                                              const LineMapMeta& meta,
                                                              const RenderOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    return core::make_error(
        ec == std::errc::permission_denied ? ErrorCode::kPermission : ErrorCode::kIo,
        "cannot create the directory " + dir + ": " + ec.message());
  }
  const std::vector<std::uint8_t> png = line_map_png(map, overlay, options);
  if (png.empty()) {
    return core::make_error(ErrorCode::kIo, (fs::path(dir) / "map.png").string() +
                                                ": libpng could not encode the picture");
  }
  const std::string files[3][2] = {
      {"map.json", line_map_json(map, meta)},
      {"map.svg", line_map_svg(map, overlay, options)},
      {"map.png", std::string(png.begin(), png.end())},
  };
  std::vector<std::string> written;
  for (const auto& f : files) {
    const std::string path = (fs::path(dir) / f[0]).string();
    if (auto ok = write_file_atomic(path, f[1]); !ok) return tl::unexpected(ok.error());
    written.push_back(path);
  }
  return written;
}

}  // namespace yawscan::drivers::map2d
