// World files: YAML (docs/worlds.md) read into a World. Every problem found is reported, each as
// `FILE:LINE:COL: key.path: reason`; furniture is expanded into boxes here.
#include "yawscan/sim/world/world_loader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <tuple>

#include "yawscan/core/near_miss.hpp"
#include "yawscan/drivers/file_io.hpp"

#ifndef YAWSCAN_SOURCE_DIR
#define YAWSCAN_SOURCE_DIR ""
#endif
#ifndef YAWSCAN_WORLDS_INSTALLED
#define YAWSCAN_WORLDS_INSTALLED "/usr/share/yawscan/worlds"
#endif

namespace yawscan::sim::world {

namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = 1e-9;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// "; did you mean 'x'?" or "; expected one of: a, b".
std::string suggestion(const std::string& key, const std::vector<std::string>& known) {
  const std::string near = core::closest_name(key, known);
  if (!near.empty()) return "; did you mean '" + near + "'?";
  return "; expected one of: " + join(known);
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Undefined:
      break;
  }
  return "an undefined value";
}

std::string item(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

struct Problem {
  int line = 0;
  int column = 0;
  std::string path;
  std::string reason;
};

class Context {
 public:
  explicit Context(std::string file) : file_(std::move(file)) {}

  void report(const YAML::Node& node, const std::string& path, const std::string& reason) {
    const YAML::Mark mark = node.IsDefined() ? node.Mark() : YAML::Mark::null_mark();
    report_at(mark, path, reason);
  }
  void report_at(const YAML::Mark& mark, const std::string& path, const std::string& reason) {
    const bool known = !mark.is_null() && mark.line >= 0;
    problems_.push_back({known ? mark.line + 1 : 0, known ? mark.column + 1 : 0, path, reason});
  }

  bool ok() const { return problems_.empty(); }

  std::string message() {
    std::stable_sort(problems_.begin(), problems_.end(), [](const Problem& a, const Problem& b) {
      return std::tie(a.line, a.column) < std::tie(b.line, b.column);
    });
    std::string s;
    for (const auto& p : problems_) {
      if (!s.empty()) s += "\n";
      s += file_;
      if (p.line > 0) s += ":" + std::to_string(p.line) + ":" + std::to_string(p.column);
      s += ": ";
      if (!p.path.empty()) s += p.path + ": ";
      s += p.reason;
    }
    return s;
  }

 private:
  std::string file_;
  std::vector<Problem> problems_;
};

// --- scalar and vector values -----------------------------------------------------------------

// A closed or half-open interval a number must lie in, with the sentence that says so.
struct Limits {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;

  std::optional<std::string> check(double v) const {
    const bool low = lo_open ? !(v > lo) : v < lo;
    if (!low && v <= hi) return std::nullopt;
    if (hi == kInf) return num(v) + " must be " + (lo_open ? "> " : ">= ") + num(lo);
    if (lo == -kInf) return num(v) + " must be <= " + num(hi);
    return num(v) + " must be within " + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + "]";
  }
};
const Limits kAny{};
const Limits kPositive{0.0, kInf, true};
const Limits kNonNegative{0.0, kInf, false};

std::optional<double> as_number(Context& ctx, const YAML::Node& node, const std::string& path,
                                const Limits& limits = kAny) {
  double v = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, v) || !std::isfinite(v)) {
    ctx.report(node, path, "expected a finite number, got " + describe(node));
    return std::nullopt;
  }
  if (auto reason = limits.check(v)) {
    ctx.report(node, path, *reason);
    return std::nullopt;
  }
  return v;
}

std::optional<bool> as_bool(Context& ctx, const YAML::Node& node, const std::string& path) {
  bool v = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, v)) {
    ctx.report(node, path, "expected true or false, got " + describe(node));
    return std::nullopt;
  }
  return v;
}

std::optional<std::string> as_string(Context& ctx, const YAML::Node& node,
                                     const std::string& path) {
  if (!node.IsScalar()) {
    ctx.report(node, path, "expected a string, got " + describe(node));
    return std::nullopt;
  }
  return node.Scalar();
}

std::optional<long long> as_integer(Context& ctx, const YAML::Node& node, const std::string& path,
                                    long long lo, long long hi) {
  long long v = 0;
  if (!node.IsScalar() || !YAML::convert<long long>::decode(node, v)) {
    ctx.report(node, path, "expected an integer, got " + describe(node));
    return std::nullopt;
  }
  if (v < lo || v > hi) {
    ctx.report(node, path,
               std::to_string(v) + " must be within [" + std::to_string(lo) + ", " +
                   std::to_string(hi) + "]");
    return std::nullopt;
  }
  return v;
}

// `[a, b, ...]` of exactly `n` finite numbers, each within `limits`.
std::optional<std::vector<double>> as_numbers(Context& ctx, const YAML::Node& node,
                                              const std::string& path, std::size_t n,
                                              const char* shape, const Limits& limits = kAny) {
  if (!node.IsSequence() || node.size() != n) {
    ctx.report(node, path, std::string("expected ") + shape + ", got " + describe(node));
    return std::nullopt;
  }
  std::vector<double> out;
  bool ok = true;
  for (std::size_t i = 0; i < n; ++i) {
    auto v = as_number(ctx, node[i], item(path, i), limits);
    ok = ok && v.has_value();
    out.push_back(v.value_or(0.0));
  }
  if (!ok) return std::nullopt;
  return out;
}

std::optional<Vector2d> as_vec2(Context& ctx, const YAML::Node& node, const std::string& path) {
  auto v = as_numbers(ctx, node, path, 2, "[x, y]");
  if (!v) return std::nullopt;
  return Vector2d((*v)[0], (*v)[1]);
}

std::optional<Vector3d> as_vec3(Context& ctx, const YAML::Node& node, const std::string& path,
                                const char* shape = "[x, y, z]", const Limits& limits = kAny) {
  auto v = as_numbers(ctx, node, path, 3, shape, limits);
  if (!v) return std::nullopt;
  return Vector3d((*v)[0], (*v)[1], (*v)[2]);
}

// A list of [x, y] points, at least `min` of them, no point repeating the one before it.
std::optional<std::vector<Vector2d>> as_points(Context& ctx, const YAML::Node& node,
                                               const std::string& path, std::size_t min,
                                               const char* what) {
  if (!node.IsSequence()) {
    ctx.report(node, path, "expected a sequence of [x, y] points, got " + describe(node));
    return std::nullopt;
  }
  if (node.size() < min) {
    ctx.report(node, path,
               std::string("a ") + what + " needs at least " + std::to_string(min) +
                   " points, got " + std::to_string(node.size()));
    return std::nullopt;
  }
  std::vector<Vector2d> points;
  bool ok = true;
  for (std::size_t i = 0; i < node.size(); ++i) {
    auto p = as_vec2(ctx, node[i], item(path, i));
    if (!p) {
      ok = false;
      continue;
    }
    if (!points.empty() && (*p - points.back()).norm() < 1e-6) {
      ctx.report(node[i], item(path, i), "repeats the point before it");
      ok = false;
    }
    points.push_back(*p);
  }
  if (!ok) return std::nullopt;
  return points;
}

// --- mappings ---------------------------------------------------------------------------------

// A mapping being read: only the keys listed are allowed; finish() refuses the others (with a
// near-miss suggestion) and duplicates.
class MapReader {
 public:
  MapReader(Context& ctx, const YAML::Node& node, std::string path,
            std::vector<std::string> allowed)
      : ctx_(ctx), node_(node), path_(std::move(path)), allowed_(std::move(allowed)) {}
  MapReader(const MapReader&) = delete;
  MapReader& operator=(const MapReader&) = delete;
  ~MapReader() {
    try {
      finish();
    } catch (const YAML::Exception& e) {
      ctx_.report_at(e.mark, path_, "cannot read this mapping: " + e.msg);
    }
  }

  Context& ctx() { return ctx_; }
  const YAML::Node& node() const { return node_; }
  std::string path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& path() const { return path_; }

  bool has(const char* key) const { return static_cast<bool>(node_[key]); }
  YAML::Node get(const char* key) const { return node_[key]; }

  void missing(const char* key, const std::string& what) {
    ctx_.report(node_, path(key), "missing; " + what);
  }

  std::optional<double> number(const char* key, const Limits& limits = kAny) {
    if (!has(key)) return std::nullopt;
    return as_number(ctx_, get(key), path(key), limits);
  }
  double number_or(const char* key, double fallback, const Limits& limits = kAny) {
    return number(key, limits).value_or(fallback);
  }
  std::optional<double> required_number(const char* key, const Limits& limits,
                                        const std::string& what) {
    if (!has(key)) {
      missing(key, what);
      return std::nullopt;
    }
    return as_number(ctx_, get(key), path(key), limits);
  }
  bool bool_or(const char* key, bool fallback) {
    if (!has(key)) return fallback;
    return as_bool(ctx_, get(key), path(key)).value_or(fallback);
  }
  std::optional<Vector2d> required_vec2(const char* key, const std::string& what) {
    if (!has(key)) {
      missing(key, what);
      return std::nullopt;
    }
    return as_vec2(ctx_, get(key), path(key));
  }

  void finish() {
    if (finished_) return;
    finished_ = true;
    std::set<std::string> seen;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const YAML::Node key_node = it->first;
      if (!key_node.IsScalar()) {
        ctx_.report(key_node, path_, "keys must be plain names, got " + describe(key_node));
        continue;
      }
      const std::string& key = key_node.Scalar();
      if (std::find(allowed_.begin(), allowed_.end(), key) == allowed_.end()) {
        ctx_.report(key_node, path(key), "unknown key" + suggestion(key, allowed_));
      } else if (!seen.insert(key).second) {
        ctx_.report(key_node, path(key), "duplicate key");
      }
    }
  }

 private:
  Context& ctx_;
  YAML::Node node_;
  std::string path_;
  std::vector<std::string> allowed_;
  bool finished_ = false;
};

bool expect_map(Context& ctx, const YAML::Node& node, const std::string& path) {
  if (node.IsMap()) return true;
  ctx.report(node, path, "expected a mapping, got " + describe(node));
  return false;
}

bool expect_sequence(Context& ctx, const YAML::Node& node, const std::string& path) {
  if (node.IsSequence()) return true;
  ctx.report(node, path, "expected a sequence, got " + describe(node));
  return false;
}

// A list item of the form `KIND: {keys}`: its kind (one of `kinds`) and its mapping.
struct Variant {
  std::string kind;
  YAML::Node body;
  std::string path;
};
std::optional<Variant> as_variant(Context& ctx, const YAML::Node& node, const std::string& path,
                                  const std::vector<std::string>& kinds) {
  const std::string form = "KIND: {...} with KIND one of " + join(kinds);
  if (!node.IsMap() || node.size() != 1) {
    ctx.report(node, path, "expected a mapping with one key, " + form + "; got " + describe(node));
    return std::nullopt;
  }
  const auto it = node.begin();
  const YAML::Node key = it->first;
  const YAML::Node body = it->second;
  if (!key.IsScalar()) {
    ctx.report(key, path, "expected " + form + ", got " + describe(key));
    return std::nullopt;
  }
  const std::string kind = key.Scalar();
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) {
    ctx.report(key, path + "." + kind, "unknown kind" + suggestion(kind, kinds));
    return std::nullopt;
  }
  const std::string body_path = path + "." + kind;
  if (!expect_map(ctx, body, body_path)) return std::nullopt;
  return Variant{kind, body, body_path};
}

// --- the world --------------------------------------------------------------------------------

class WorldReader {
 public:
  WorldReader(Context& ctx, World& world) : ctx_(ctx), w_(world) {}

  void read(const YAML::Node& root) {
    MapReader top(ctx_, root, "",
                  {"name", "description", "materials", "wall_defaults", "ceiling_z", "floors",
                   "walls", "boxes", "cylinders", "furniture", "people", "robot"});
    if (top.has("name")) {
      if (auto s = as_string(ctx_, top.get("name"), "name")) w_.name = *s;
    }
    if (top.has("description")) (void)as_string(ctx_, top.get("description"), "description");
    w_.materials = {Material{"default", 0.5}};
    if (top.has("materials")) materials(top.get("materials"));
    if (top.has("ceiling_z")) w_.ceiling_z_m = top.number("ceiling_z", kPositive);
    if (top.has("floors")) floors(top.get("floors"));
    if (top.has("wall_defaults")) wall_defaults(top.get("wall_defaults"));
    if (top.has("walls")) walls(top.get("walls"));
    if (top.has("boxes")) boxes(top.get("boxes"));
    if (top.has("cylinders")) cylinders(top.get("cylinders"));
    if (top.has("furniture")) furniture(top.get("furniture"));
    if (top.has("people")) people(top.get("people"));
    if (top.has("robot")) robot(top.get("robot"));
  }

 private:
  int material(MapReader& m, int fallback) {
    if (!m.has("material")) return fallback;
    const std::string path = m.path("material");
    auto name = as_string(ctx_, m.get("material"), path);
    if (!name) return fallback;
    std::vector<std::string> known;
    for (std::size_t i = 0; i < w_.materials.size(); ++i) {
      if (w_.materials[i].name == *name) return static_cast<int>(i);
      known.push_back(w_.materials[i].name);
    }
    ctx_.report(m.get("material"), path,
                "unknown material '" + *name + "'" + suggestion(*name, known) +
                    " (materials are declared under `materials:`)");
    return fallback;
  }

  void materials(const YAML::Node& node) {
    if (!expect_map(ctx_, node, "materials")) return;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const YAML::Node key = it->first;
      const YAML::Node value = it->second;
      if (!key.IsScalar() || key.Scalar().empty()) {
        ctx_.report(key, "materials", "material names must be plain names, got " + describe(key));
        continue;
      }
      const std::string name = key.Scalar();
      const std::string path = "materials." + name;
      std::optional<double> r;
      if (value.IsMap()) {
        MapReader m(ctx_, value, path, {"reflectivity"});
        r = m.required_number("reflectivity", Limits{0.0, 1.0},
                              "a material's diffuse reflectivity, 0..1");
      } else {
        r = as_number(ctx_, value, path, Limits{0.0, 1.0});
      }
      if (!r) continue;
      auto same = std::find_if(w_.materials.begin(), w_.materials.end(),
                               [&](const Material& mat) { return mat.name == name; });
      if (same == w_.materials.begin()) {
        same->reflectivity = *r;  // `default` may be retuned
      } else if (same != w_.materials.end()) {
        ctx_.report(key, path, "duplicate material");
      } else {
        w_.materials.push_back(Material{name, *r});
      }
    }
  }

  void floors(const YAML::Node& node) {
    if (!expect_sequence(ctx_, node, "floors")) return;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string path = item("floors", i);
      if (!expect_map(ctx_, node[i], path)) continue;
      MapReader m(ctx_, node[i], path, {"polygon", "rect", "z", "material"});
      FloorRegion f;
      if (m.has("polygon") == m.has("rect")) {
        ctx_.report(node[i], path,
                    "give either `polygon: [[x, y], ...]` or `rect: [x_min, y_min, x_max, "
                    "y_max]`, not both or neither");
      } else if (m.has("polygon")) {
        if (auto p = as_points(ctx_, m.get("polygon"), m.path("polygon"), 3, "polygon")) {
          f.polygon = *p;
          if (f.polygon.size() > 3 && (f.polygon.back() - f.polygon.front()).norm() < 1e-6) {
            f.polygon.pop_back();  // a repeated first point closes nothing new
          }
        }
      } else {
        auto r = as_numbers(ctx_, m.get("rect"), m.path("rect"), 4, "[x_min, y_min, x_max, y_max]");
        if (r && ((*r)[2] <= (*r)[0] || (*r)[3] <= (*r)[1])) {
          ctx_.report(m.get("rect"), m.path("rect"), "x_max must exceed x_min and y_max y_min");
        } else if (r) {
          f.polygon = {
              {(*r)[0], (*r)[1]}, {(*r)[2], (*r)[1]}, {(*r)[2], (*r)[3]}, {(*r)[0], (*r)[3]}};
        }
      }
      if (f.polygon.size() >= 3) {
        double area2 = 0.0;
        for (std::size_t k = 0; k < f.polygon.size(); ++k) {
          const Vector2d& a = f.polygon[k];
          const Vector2d& b = f.polygon[(k + 1) % f.polygon.size()];
          area2 += a.x() * b.y() - b.x() * a.y();
        }
        if (std::abs(area2) < 1e-9) {
          ctx_.report(node[i], path, "the floor polygon has no area");
          f.polygon.clear();
        } else if (area2 < 0.0) {
          std::reverse(f.polygon.begin(), f.polygon.end());  // counter-clockwise, as promised
        }
      }
      f.z_m = m.number_or("z", 0.0, Limits{-10.0, 10.0});
      f.material = material(m, 0);
      if (!f.polygon.empty()) w_.floors.push_back(std::move(f));
    }
  }

  struct WallDefaults {
    double height = Wall{}.height_m;
    double thickness = Wall{}.thickness_m;
    double base_z = Wall{}.base_z_m;
    int material = 0;
  };

  void wall_defaults(const YAML::Node& node) {
    if (!expect_map(ctx_, node, "wall_defaults")) return;
    MapReader m(ctx_, node, "wall_defaults", {"height", "thickness", "base_z", "material"});
    defaults_.height = m.number_or("height", defaults_.height, kPositive);
    defaults_.thickness = m.number_or("thickness", defaults_.thickness, Limits{0.0, 2.0, true});
    defaults_.base_z = m.number_or("base_z", defaults_.base_z);
    defaults_.material = material(m, defaults_.material);
  }

  void walls(const YAML::Node& node) {
    if (!expect_sequence(ctx_, node, "walls")) return;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string path = item("walls", i);
      if (!expect_map(ctx_, node[i], path)) continue;
      MapReader m(ctx_, node[i], path,
                  {"points", "closed", "height", "thickness", "base_z", "material", "openings"});
      Wall wall;
      wall.height_m = m.number_or("height", defaults_.height, kPositive);
      wall.thickness_m = m.number_or("thickness", defaults_.thickness, Limits{0.0, 2.0, true});
      wall.base_z_m = m.number_or("base_z", defaults_.base_z);
      wall.material = material(m, defaults_.material);
      const bool closed = m.bool_or("closed", false);
      if (!m.has("points")) {
        m.missing("points", "a wall is a polyline `points: [[x, y], [x, y], ...]`");
        continue;
      }
      auto points = as_points(ctx_, m.get("points"), m.path("points"), closed ? 3 : 2,
                              closed ? "closed wall" : "wall");
      if (!points) continue;
      wall.polyline = *points;
      if (closed) {
        if ((wall.polyline.back() - wall.polyline.front()).norm() < 1e-6) {
          ctx_.report(m.get("points"), m.path("points"),
                      "a closed wall joins its last point to its first itself; do not repeat it");
          continue;
        }
        wall.polyline.push_back(wall.polyline.front());
      }
      if (m.has("openings")) openings(m, wall);
      w_.walls.push_back(std::move(wall));
    }
  }

  void openings(MapReader& wall_map, Wall& wall) {
    const YAML::Node node = wall_map.get("openings");
    const std::string list_path = wall_map.path("openings");
    if (!expect_sequence(ctx_, node, list_path)) return;
    std::vector<double> cumulative{0.0};  // along-distance of each polyline point
    for (std::size_t k = 1; k < wall.polyline.size(); ++k) {
      cumulative.push_back(cumulative.back() + (wall.polyline[k] - wall.polyline[k - 1]).norm());
    }
    const double length = cumulative.back();
    for (std::size_t j = 0; j < node.size(); ++j) {
      auto v = as_variant(ctx_, node[j], item(list_path, j), {"door", "window"});
      if (!v) continue;
      const bool door = v->kind == "door";
      std::vector<std::string> keys{"along", "width", "head"};
      if (!door) keys.push_back("sill");
      MapReader m(ctx_, v->body, v->path, keys);
      Opening o;
      o.width_m = door ? 0.9 : 1.2;
      o.sill_m = door ? 0.0 : 0.9;
      o.head_m = door ? 2.0 : 2.1;
      auto along = m.required_number("along", kNonNegative,
                                     "where the opening starts, metres along the wall from its "
                                     "first point");
      auto width = m.number("width", kPositive);
      auto sill = m.number("sill", kNonNegative);
      auto head = m.number("head", kPositive);
      if (!along || (m.has("width") && !width) || (m.has("sill") && !sill) ||
          (m.has("head") && !head)) {
        continue;
      }
      o.along_m = *along;
      o.width_m = width.value_or(o.width_m);
      o.sill_m = sill.value_or(o.sill_m);
      o.head_m = head.value_or(o.head_m);
      const YAML::Node at = m.get("along");
      if (o.head_m > wall.height_m + kEps) {
        ctx_.report(m.has("head") ? m.get("head") : v->body, m.path("head"),
                    num(o.head_m) + " m is above the wall's top (height " + num(wall.height_m) +
                        " m); lower the head or raise the wall");
        continue;
      }
      if (o.sill_m >= o.head_m) {
        ctx_.report(
            m.has("sill") ? m.get("sill") : v->body, m.path("sill"),
            "the sill (" + num(o.sill_m) + " m) must be below the head (" + num(o.head_m) + " m)");
        continue;
      }
      const double end = o.along_m + o.width_m;
      if (end > length + kEps) {
        ctx_.report(at, m.path("along"),
                    "the opening ends at " + num(end) + " m, beyond the wall's end at " +
                        num(length) + " m");
        continue;
      }
      std::size_t piece = 0;
      while (piece + 2 < cumulative.size() && o.along_m >= cumulative[piece + 1] - kEps) ++piece;
      if (end > cumulative[piece + 1] + kEps) {
        ctx_.report(at, m.path("along"),
                    "the opening crosses the wall's corner at " + num(cumulative[piece + 1]) +
                        " m; an opening must lie on one straight piece of the wall");
        continue;
      }
      bool overlaps = false;
      for (const auto& other : wall.openings) {
        if (o.along_m < other.along_m + other.width_m - kEps && other.along_m < end - kEps) {
          ctx_.report(at, m.path("along"),
                      "overlaps the opening at " + num(other.along_m) + ".." +
                          num(other.along_m + other.width_m) + " m");
          overlaps = true;
          break;
        }
      }
      if (!overlaps) wall.openings.push_back(o);
    }
    std::sort(wall.openings.begin(), wall.openings.end(),
              [](const Opening& a, const Opening& b) { return a.along_m < b.along_m; });
  }

  // Where a thing stands: `base_z` if given, else the floor under `at`.
  double base_z(MapReader& m, const Vector2d& at) { return m.number_or("base_z", w_.floor_z(at)); }

  void boxes(const YAML::Node& node) {
    if (!expect_sequence(ctx_, node, "boxes")) return;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string path = item("boxes", i);
      if (!expect_map(ctx_, node[i], path)) continue;
      MapReader m(ctx_, node[i], path, {"at", "size", "yaw_deg", "base_z", "material"});
      auto at = m.required_vec2("at", "the centre of the box's footprint, [x, y]");
      std::optional<Vector3d> size;
      if (m.has("size")) {
        size = as_vec3(ctx_, m.get("size"), m.path("size"), "[size_x, size_y, size_z]", kPositive);
      } else {
        m.missing("size", "the box's [size_x, size_y, size_z] in metres");
      }
      const double yaw = m.number_or("yaw_deg", 0.0) * kDegToRad;
      const int mat = material(m, 0);
      if (!at || !size) continue;
      w_.boxes.push_back(Box{Vector3d(at->x(), at->y(), base_z(m, *at)), *size, yaw, mat});
    }
  }

  void cylinders(const YAML::Node& node) {
    if (!expect_sequence(ctx_, node, "cylinders")) return;
    for (std::size_t i = 0; i < node.size(); ++i) {
      auto v = as_variant(ctx_, node[i], item("cylinders", i), {"pillar", "pipe"});
      if (!v) continue;
      if (v->kind == "pillar") {
        MapReader m(ctx_, v->body, v->path, {"at", "radius", "height", "base_z", "material"});
        auto at = m.required_vec2("at", "the pillar's axis, [x, y]");
        auto radius = m.required_number("radius", kPositive, "the pillar's radius in metres");
        const int mat = material(m, 0);
        if (!at) continue;
        const double z0 = base_z(m, *at);
        std::optional<double> height;
        if (m.has("height")) {
          height = m.number("height", kPositive);
        } else if (w_.ceiling_z_m && *w_.ceiling_z_m > z0) {
          height = *w_.ceiling_z_m - z0;
        } else {
          m.missing("height", "a pillar reaches the ceiling only when `ceiling_z` is set");
        }
        if (!radius || !height) continue;
        w_.cylinders.push_back(
            Cylinder{Vector3d(at->x(), at->y(), z0), Vector3d::UnitZ(), *height, *radius, mat});
      } else {
        MapReader m(ctx_, v->body, v->path, {"from", "to", "radius", "material"});
        std::optional<Vector3d> from, to;
        if (m.has("from"))
          from = as_vec3(ctx_, m.get("from"), m.path("from"));
        else
          m.missing("from", "one end of the pipe's axis, [x, y, z]");
        if (m.has("to"))
          to = as_vec3(ctx_, m.get("to"), m.path("to"));
        else
          m.missing("to", "the other end of the pipe's axis, [x, y, z]");
        auto radius = m.required_number("radius", kPositive, "the pipe's radius in metres");
        const int mat = material(m, 0);
        if (!from || !to || !radius) continue;
        const double length = (*to - *from).norm();
        if (length < 1e-6) {
          ctx_.report(m.get("to"), m.path("to"), "the pipe's ends coincide; it has no length");
          continue;
        }
        w_.cylinders.push_back(Cylinder{*from, (*to - *from) / length, length, *radius, mat});
      }
    }
  }

  // A piece of furniture's frame: footprint centre, yaw, floor height.
  struct Frame {
    Vector2d at;
    double yaw = 0.0;
    double z0 = 0.0;
    int material = 0;
  };

  // A box of the piece: centred at local (u, v), from local height z_lo, size (su, sv, sz).
  void part(const Frame& f, double u, double v, double z_lo, double su, double sv, double sz) {
    const double c = std::cos(f.yaw);
    const double s = std::sin(f.yaw);
    const Vector2d xy = f.at + Vector2d(c * u - s * v, s * u + c * v);
    w_.boxes.push_back(
        Box{Vector3d(xy.x(), xy.y(), f.z0 + z_lo), Vector3d(su, sv, sz), f.yaw, f.material});
  }

  // Four square legs of side `leg` under the corners of an l x d footprint, `height` tall.
  void legs(const Frame& f, double l, double d, double leg, double height) {
    for (const double su : {-1.0, 1.0}) {
      for (const double sv : {-1.0, 1.0}) {
        part(f, su * (l - leg) / 2.0, sv * (d - leg) / 2.0, 0.0, leg, leg, height);
      }
    }
  }

  void furniture(const YAML::Node& node) {
    if (!expect_sequence(ctx_, node, "furniture")) return;
    for (std::size_t i = 0; i < node.size(); ++i) {
      auto v = as_variant(ctx_, node[i], item("furniture", i), {"table", "desk", "chair", "shelf"});
      if (!v) continue;
      std::vector<std::string> keys{"at", "yaw_deg", "size", "base_z", "material"};
      Vector3d size_default;
      if (v->kind == "table") {
        keys.insert(keys.end(), {"top", "leg"});
        size_default = {1.2, 0.8, 0.75};
      } else if (v->kind == "desk") {
        keys.insert(keys.end(), {"top", "leg", "panel"});
        size_default = {1.6, 0.8, 0.75};
      } else if (v->kind == "chair") {
        keys.insert(keys.end(), {"seat", "leg"});
        size_default = {0.45, 0.45, 0.9};
      } else {
        keys.insert(keys.end(), {"boards", "board", "post", "back"});
        size_default = {1.0, 0.4, 1.8};
      }
      MapReader m(ctx_, v->body, v->path, keys);
      auto at = m.required_vec2("at", "the centre of its footprint, [x, y]");
      Vector3d size = size_default;
      bool ok = at.has_value();
      if (m.has("size")) {
        auto s = as_vec3(ctx_, m.get("size"), m.path("size"), "[length, depth, height]", kPositive);
        ok = ok && s.has_value();
        size = s.value_or(size);
      }
      Frame f;
      f.yaw = m.number_or("yaw_deg", 0.0) * kDegToRad;
      f.material = material(m, 0);
      if (!ok) continue;
      f.at = *at;
      f.z0 = base_z(m, *at);
      const double l = size.x(), d = size.y(), h = size.z();
      const double narrow = std::min(l, d);
      // A thickness below the piece's own size: the rule every part dimension obeys.
      auto dim = [&](const char* key, double fallback, double below, const char* of) {
        auto x = m.number(key, kPositive);
        if (m.has(key) && !x) {
          ok = false;
          return fallback;
        }
        const double value = x.value_or(fallback);
        if (value >= below) {
          ctx_.report(m.has(key) ? m.get(key) : v->body, m.path(key),
                      num(value) + " m must be less than " + of + " (" + num(below) + " m)");
          ok = false;
        }
        return value;
      };
      if (v->kind == "table" || v->kind == "desk") {
        const double top = dim("top", v->kind == "table" ? 0.04 : 0.03, h, "the height");
        const double leg =
            dim("leg", v->kind == "table" ? 0.06 : 0.05, narrow / 2.0, "half the narrower side");
        double panel = 0.0;
        if (v->kind == "desk") {
          panel = m.number("panel", kNonNegative).value_or(0.35);
          if (panel >= h - top) {
            ctx_.report(m.has("panel") ? m.get("panel") : v->body, m.path("panel"),
                        num(panel) + " m must be less than the space under the top (" +
                            num(h - top) + " m)");
            ok = false;
          }
        }
        if (!ok) continue;
        part(f, 0.0, 0.0, h - top, l, d, top);
        legs(f, l, d, leg, h - top);
        if (panel > 0.0) {  // the modesty panel at the back (+v) between the back legs
          part(f, 0.0, (d - leg) / 2.0, h - top - panel, l - 2.0 * leg, 0.02, panel);
        }
      } else if (v->kind == "chair") {
        const double seat = dim("seat", 0.45, h, "the backrest's top (size[2])");
        const double leg = dim("leg", 0.03, narrow / 2.0, "half the narrower side");
        if (ok && seat < 0.1) {
          ctx_.report(m.has("seat") ? m.get("seat") : v->body, m.path("seat"),
                      num(seat) + " m is too low for a seat; it must be at least 0.1 m");
          ok = false;
        }
        if (!ok) continue;
        constexpr double kSeat = 0.04;  // seat board thickness
        constexpr double kBack = 0.03;  // backrest thickness
        legs(f, l, d, leg, seat - kSeat);
        part(f, 0.0, 0.0, seat - kSeat, l, d, kSeat);
        const double back_lo = seat + 0.15;  // an open gap between seat and backrest
        if (h > back_lo + 0.05) part(f, 0.0, (d - kBack) / 2.0, back_lo, l, kBack, h - back_lo);
      } else {
        long long boards = 5;
        if (m.has("boards")) {
          auto b = as_integer(ctx_, m.get("boards"), m.path("boards"), 1, 50);
          ok = ok && b.has_value();
          boards = b.value_or(boards);
        }
        const double board =
            dim("board", 0.02, h / static_cast<double>(boards + 1), "the height over boards + 1");
        const double post = dim("post", 0.04, narrow / 2.0, "half the narrower side");
        const bool back = m.bool_or("back", false);
        if (!ok) continue;
        legs(f, l, d, post, h);
        const double inner = l - 2.0 * post;
        constexpr double kLowest = 0.1;  // the bottom board's underside
        for (long long k = 0; k < boards; ++k) {
          const double z = boards == 1 ? h - board
                                       : std::min(kLowest, h / 4.0) +
                                             static_cast<double>(k) *
                                                 (h - board - std::min(kLowest, h / 4.0)) /
                                                 static_cast<double>(boards - 1);
          part(f, 0.0, 0.0, z, inner, d, board);
        }
        if (back) part(f, 0.0, (d - 0.01) / 2.0, 0.0, inner, 0.01, h);
      }
    }
  }

  void people(const YAML::Node& node) {
    if (!expect_sequence(ctx_, node, "people")) return;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string path = item("people", i);
      if (!expect_map(ctx_, node[i], path)) continue;
      MapReader m(ctx_, node[i], path,
                  {"path", "speed_m_s", "start_s", "loop", "radius", "height", "material"});
      Person p;
      p.speed_m_s = m.number_or("speed_m_s", p.speed_m_s, Limits{0.2, 2.5});
      p.start_s = m.number_or("start_s", p.start_s, kNonNegative);
      p.loop = m.bool_or("loop", p.loop);
      p.radius_m = m.number_or("radius", p.radius_m, Limits{0.1, 0.6});
      p.height_m = m.number_or("height", p.height_m, Limits{0.5, 2.5});
      p.material = material(m, 0);
      if (!m.has("path")) {
        m.missing("path", "the waypoints the person walks, [[x, y], [x, y], ...]");
        continue;
      }
      auto points = as_points(ctx_, m.get("path"), m.path("path"), 2, "person's path");
      if (!points) continue;
      p.path = *points;
      if (p.loop && (p.path.back() - p.path.front()).norm() < 1e-6) {
        p.path.pop_back();  // a looping path closes itself
        if (p.path.size() < 2) {
          ctx_.report(m.get("path"), m.path("path"), "a looping path needs two distinct points");
          continue;
        }
      }
      w_.people.push_back(std::move(p));
    }
  }

  void robot(const YAML::Node& node) {
    if (!expect_map(ctx_, node, "robot")) return;
    MapReader m(ctx_, node, "robot", {"start", "route"});
    if (m.has("start")) {
      if (auto s = as_vec3(ctx_, m.get("start"), m.path("start"), "[x, y, yaw_deg]")) {
        w_.start = Vector3d(s->x(), s->y(), s->z() * kDegToRad);
      }
    }
    if (!m.has("route")) return;
    const YAML::Node route = m.get("route");
    if (!expect_map(ctx_, route, "robot.route")) return;
    MapReader r(ctx_, route, "robot.route", {"waypoints", "speed_m_s", "turn_rate_deg_s", "loop"});
    w_.route.speed_m_s = r.number_or("speed_m_s", w_.route.speed_m_s, Limits{0.05, 2.0});
    if (r.has("turn_rate_deg_s")) {
      if (auto t = r.number("turn_rate_deg_s", Limits{1.0, 360.0})) {
        w_.route.turn_rad_s = *t * kDegToRad;
      }
    }
    w_.route.loop = r.bool_or("loop", w_.route.loop);
    if (!r.has("waypoints")) {
      r.missing("waypoints", "the points the robot drives to, [[x, y], {at: [x, y], stop_s: 5}]");
      return;
    }
    const YAML::Node list = r.get("waypoints");
    const std::string list_path = r.path("waypoints");
    if (!expect_sequence(ctx_, list, list_path)) return;
    if (list.size() == 0) ctx_.report(list, list_path, "a route needs at least one waypoint");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string path = item(list_path, i);
      RouteWaypoint wp;
      if (list[i].IsMap()) {
        MapReader p(ctx_, list[i], path, {"at", "stop_s"});
        auto at = p.required_vec2("at", "the waypoint, [x, y]");
        wp.stop_s = p.number_or("stop_s", 0.0, Limits{0.0, 3600.0});
        if (!at) continue;
        wp.xy = *at;
      } else if (list[i].IsSequence()) {
        auto at = as_vec2(ctx_, list[i], path);
        if (!at) continue;
        wp.xy = *at;
      } else {
        ctx_.report(list[i], path,
                    "expected [x, y] or {at: [x, y], stop_s: S}, got " + describe(list[i]));
        continue;
      }
      w_.route.waypoints.push_back(wp);
    }
  }

  Context& ctx_;
  World& w_;
  WallDefaults defaults_;
};

std::string stem_of(const std::string& name) {
  std::string stem = fs::path(name).stem().string();
  return stem.empty() ? name : stem;
}

bool is_file(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

}  // namespace

core::Expected<World> load_world_text(const std::string& yaml, const std::string& name_for_errors) {
  Context ctx(name_for_errors);
  World world;
  world.name = stem_of(name_for_errors);
  world.materials = {Material{"default", 0.5}};
  try {
    const YAML::Node root = YAML::Load(yaml);
    if (!root.IsDefined() || root.IsNull()) {
      ctx.report_at(YAML::Mark::null_mark(), "",
                    "the world is empty; it needs at least `walls:` (see docs/worlds.md)");
    } else if (!root.IsMap()) {
      ctx.report(
          root, "",
          "the top level must be a mapping (name, materials, walls, ...), got " + describe(root));
    } else {
      WorldReader(ctx, world).read(root);
    }
  } catch (const YAML::ParserException& e) {
    Context syntax(name_for_errors);
    syntax.report_at(e.mark, "", "YAML syntax error: " + e.msg);
    return core::make_error(core::ErrorCode::kParse, syntax.message());
  } catch (const YAML::Exception& e) {
    ctx.report_at(e.mark, "", "cannot read this YAML: " + e.msg);
  }
  if (!ctx.ok()) return core::make_error(core::ErrorCode::kInvalidArgument, ctx.message());
  return world;
}

core::Expected<World> load_world(const std::string& path) {
  auto text = drivers::read_file(path);
  if (!text) return tl::unexpected(text.error());
  return load_world_text(*text, path);
}

std::vector<std::string> world_search_dirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("YAWSCAN_WORLDS"); env != nullptr && *env != '\0') {
    dirs.emplace_back(env);
  }
  const std::string source = YAWSCAN_SOURCE_DIR;
  if (!source.empty()) dirs.push_back(source + "/config/worlds");
  const std::string installed = YAWSCAN_WORLDS_INSTALLED;  // CMAKE_INSTALL_PREFIX's share/...
  if (installed != "/usr/share/yawscan/worlds") dirs.push_back(installed);
  dirs.emplace_back("/usr/share/yawscan/worlds");
  return dirs;
}

std::string find_world(const std::string& name_or_path) {
  if (name_or_path.empty() || is_file(name_or_path)) return name_or_path;
  const bool has_suffix = fs::path(name_or_path).extension() == ".yaml";
  for (const auto& dir : world_search_dirs()) {
    const std::string candidate = dir + "/" + name_or_path + (has_suffix ? "" : ".yaml");
    if (is_file(candidate)) return candidate;
  }
  return name_or_path;
}

core::Expected<World> load_named_world(const std::string& name_or_path) {
  const std::string path = find_world(name_or_path);
  if (!is_file(path)) {
    const auto names = available_worlds();
    return core::make_error(core::ErrorCode::kNotFound,
                            "no world '" + name_or_path + "': not a file, and not a world in " +
                                join(world_search_dirs()) + "; shipped worlds: " +
                                (names.empty() ? std::string("none found") : join(names)) +
                                " (set YAWSCAN_WORLDS to a folder of world files)");
  }
  return load_world(path);
}

std::vector<std::string> available_worlds() {
  std::set<std::string> names;
  for (const auto& dir : world_search_dirs()) {
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() == ".yaml" && is_file(it->path().string())) {
        names.insert(it->path().stem().string());
      }
    }
  }
  return {names.begin(), names.end()};
}

}  // namespace yawscan::sim::world
