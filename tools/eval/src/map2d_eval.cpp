// 2D map evaluation (see header): walls.json read back, the walls' outline in plan, what the true
// trajectory could observe (ray casting over a uniform grid), and the map's and path's scores.
#include "yawscan/eval/map2d_eval.hpp"

#include <nlohmann/json.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>

#include "yawscan/drivers/file_io.hpp"

namespace yawscan::eval {

namespace {

using core::ErrorCode;
using core::map2d::Pose2;
using Eigen::Vector2d;
using Json = nlohmann::json;

constexpr double kSameM = 1e-6;  // points this close are the same point

double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// ---- walls.json ------------------------------------------------------------------------------

// Reads members of walls.json, remembering the first problem as "NAME: PATH: reason".
class WallsReader {
 public:
  explicit WallsReader(const std::string& name) : name_(name) {}

  bool fail(const std::string& path, const std::string& reason) {
    if (error_.empty()) error_ = name_ + ": " + (path.empty() ? "" : path + ": ") + reason;
    return false;
  }
  const std::string& error() const { return error_; }

  const Json* member(const Json& object, const char* key, const std::string& path, bool required) {
    const auto it = object.find(key);
    if (it == object.end()) {
      if (required) fail(path, std::string("lacks \"") + key + "\"");
      return nullptr;
    }
    return &*it;
  }

  bool number(const Json& object, const char* key, const std::string& path, double& out,
              bool required = true) {
    const Json* v = member(object, key, path, required);
    if (v == nullptr) return !required;
    if (!v->is_number() || !std::isfinite(v->get<double>())) {
      return fail(path + "." + key, "expected a number");
    }
    out = v->get<double>();
    return true;
  }

  bool text(const Json& object, const char* key, const std::string& path, std::string& out,
            bool required) {
    const Json* v = member(object, key, path, required);
    if (v == nullptr) return !required;
    if (!v->is_string()) return fail(path + "." + key, "expected a string");
    out = v->get<std::string>();
    return true;
  }

  bool point(const Json& v, const std::string& path, Vector2d& out) {
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
        !std::isfinite(v[0].get<double>()) || !std::isfinite(v[1].get<double>())) {
      return fail(path, "expected [x, y] (two numbers)");
    }
    out = {v[0].get<double>(), v[1].get<double>()};
    return true;
  }

  bool point(const Json& object, const char* key, const std::string& path, Vector2d& out) {
    const Json* v = member(object, key, path, true);
    return v != nullptr && point(*v, path + "." + key, out);
  }

  const Json* array(const Json& object, const char* key, const std::string& path, bool required) {
    const Json* v = member(object, key, path, required);
    if (v != nullptr && !v->is_array()) {
      fail(path.empty() ? key : path + "." + key, "expected an array");
      return nullptr;
    }
    return v;
  }

 private:
  const std::string& name_;
  std::string error_;
};

bool read_wall(WallsReader& r, const Json& w, std::size_t index, TrueWall& out) {
  const std::string path = "walls[" + std::to_string(index) + "]";
  if (!w.is_object()) return r.fail(path, "expected an object");
  double id = static_cast<double>(index);
  if (!r.number(w, "id", path, id, false)) return false;
  if (id < 0.0 || id != std::floor(id)) return r.fail(path + ".id", "expected a whole number >= 0");
  out.id = static_cast<std::size_t>(id);
  if (!r.text(w, "material", path, out.material, false)) return false;
  if (!r.number(w, "base_z_m", path, out.base_z_m) ||
      !r.number(w, "height_m", path, out.height_m) ||
      !r.number(w, "thickness_m", path, out.thickness_m)) {
    return false;
  }
  if (out.thickness_m < 0.0) return r.fail(path + ".thickness_m", "must be >= 0");
  if (out.height_m < 0.0) return r.fail(path + ".height_m", "must be >= 0");

  const Json* polyline = r.array(w, "polyline", path, true);
  if (polyline == nullptr) return false;
  for (std::size_t k = 0; k < polyline->size(); ++k) {
    Vector2d p;
    if (!r.point((*polyline)[k], path + ".polyline[" + std::to_string(k) + "]", p)) return false;
    out.polyline.push_back(p);
  }
  const Json* segments = r.array(w, "segments", path, true);
  if (segments == nullptr) return false;
  for (std::size_t k = 0; k < segments->size(); ++k) {
    const std::string sp = path + ".segments[" + std::to_string(k) + "]";
    const Json& s = (*segments)[k];
    if (!s.is_object()) return r.fail(sp, "expected an object with \"from\" and \"to\"");
    WallSegment seg;
    if (!r.point(s, "from", sp, seg.from) || !r.point(s, "to", sp, seg.to)) return false;
    out.segments.push_back(seg);
  }
  const Json* openings = r.array(w, "openings", path, false);
  if (openings == nullptr) return r.error().empty();
  for (std::size_t k = 0; k < openings->size(); ++k) {
    const std::string op = path + ".openings[" + std::to_string(k) + "]";
    const Json& o = (*openings)[k];
    if (!o.is_object()) return r.fail(op, "expected an object");
    WallOpening g;
    if (!r.text(o, "kind", op, g.kind, true)) return false;
    if (g.kind != "door" && g.kind != "window") {
      return r.fail(op + ".kind", "\"" + g.kind + "\" is not door or window");
    }
    if (!r.number(o, "along_m", op, g.along_m, false) ||
        !r.number(o, "width_m", op, g.width_m, false) || !r.number(o, "sill_m", op, g.sill_m) ||
        !r.number(o, "head_m", op, g.head_m) || !r.point(o, "from", op, g.from) ||
        !r.point(o, "to", op, g.to)) {
      return false;
    }
    out.openings.push_back(g);
  }
  return true;
}

// ---- faces -----------------------------------------------------------------------------------

// A solid piece of wall in plan: the rectangle along A -> B (ends already extended at joints),
// half_t either side.
struct Box {
  Vector2d a, b, d, n;
  double length = 0.0, half_t = 0.0;
};

struct RawFace {
  WallFace face;
  std::size_t box = 0;
};

bool is_joint(const TrueWall& w, const Vector2d& p) {
  const auto& poly = w.polyline;
  const bool closed = poly.size() > 2 && (poly.front() - poly.back()).norm() < kSameM;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    if ((poly[k] - p).norm() >= kSameM) continue;
    if ((k > 0 && k + 1 < poly.size()) || closed) return true;
  }
  return false;
}

// The wall's solid centreline pieces under the options, pieces that continue each other in line
// joined (a closed window between two segments makes one piece).
std::vector<WallSegment> solid_pieces(const TrueWall& w, const WallFaceOptions& options) {
  std::vector<WallSegment> pieces = w.segments;
  for (const WallOpening& o : w.openings) {
    bool solid = false;
    if (options.close_windows && o.kind == "window") solid = true;
    if (options.scan_height_m) {
      const double z = *options.scan_height_m - w.base_z_m;
      if (!(o.sill_m < z && z < o.head_m)) solid = true;
    }
    if (solid) pieces.push_back({o.from, o.to});
  }
  std::erase_if(pieces, [](const WallSegment& s) { return (s.to - s.from).norm() < kSameM; });
  for (bool joined = true; joined;) {
    joined = false;
    for (std::size_t i = 0; i < pieces.size() && !joined; ++i) {
      for (std::size_t j = 0; j < pieces.size() && !joined; ++j) {
        if (i == j || (pieces[i].to - pieces[j].from).norm() >= kSameM) continue;
        const Vector2d di = (pieces[i].to - pieces[i].from).normalized();
        const Vector2d dj = (pieces[j].to - pieces[j].from).normalized();
        if (di.dot(dj) < 1.0 - 1e-9) continue;
        pieces[i].to = pieces[j].to;
        pieces.erase(pieces.begin() + static_cast<std::ptrdiff_t>(j));
        joined = true;
      }
    }
  }
  return pieces;
}

// The interval of t in [0, 1] where a + t (b - a) lies inside the box; nullopt when it does not
// enter its interior. A face on the box's outline (an abutting wall) is not inside it.
std::optional<std::pair<double, double>> inside(const Vector2d& a, const Vector2d& b,
                                                const Box& box) {
  if (box.half_t <= 2.0 * kSameM || box.length <= 2.0 * kSameM) return std::nullopt;
  double lo = 0.0, hi = 1.0;
  const auto slab = [&](const Vector2d& axis, double from, double to) {
    const double alpha = (a - box.a).dot(axis);
    const double beta = (b - a).dot(axis);
    if (std::abs(beta) < 1e-9) {  // along the slab: inside only if clearly within it
      if (!(from + kSameM < alpha && alpha < to - kSameM)) hi = -1.0;
      return;
    }
    double t1 = (from - alpha) / beta, t2 = (to - alpha) / beta;
    if (t1 > t2) std::swap(t1, t2);
    lo = std::max(lo, t1);
    hi = std::min(hi, t2);
  };
  slab(box.n, -box.half_t, box.half_t);
  slab(box.d, 0.0, box.length);
  if ((hi - lo) * (b - a).norm() <= kSameM) return std::nullopt;
  return std::pair{lo, hi};
}

// Faces in the same line with the same normal that overlap or touch become one.
void join_in_line(std::vector<WallFace>& faces) {
  for (bool joined = true; joined;) {
    joined = false;
    for (std::size_t i = 0; i < faces.size() && !joined; ++i) {
      for (std::size_t j = i + 1; j < faces.size() && !joined; ++j) {
        WallFace& f = faces[i];
        const WallFace& g = faces[j];
        if (f.normal.dot(g.normal) < 1.0 - 1e-9) continue;
        if (std::abs((g.a - f.a).dot(f.normal)) > kSameM ||
            std::abs((g.b - f.a).dot(f.normal)) > kSameM) {
          continue;
        }
        const Vector2d u(f.normal.y(), -f.normal.x());
        const double f0 = std::min(f.a.dot(u), f.b.dot(u)), f1 = std::max(f.a.dot(u), f.b.dot(u));
        const double g0 = std::min(g.a.dot(u), g.b.dot(u)), g1 = std::max(g.a.dot(u), g.b.dot(u));
        if (g0 > f1 + kSameM || f0 > g1 + kSameM) continue;
        const double lo = std::min(f0, g0), hi = std::max(f1, g1);
        const Vector2d base = f.a - u * f.a.dot(u);  // the line's point at u = 0
        f.a = base + u * lo;
        f.b = base + u * hi;
        f.reveal = f.reveal && g.reveal;
        faces.erase(faces.begin() + static_cast<std::ptrdiff_t>(j));
        joined = true;
      }
    }
  }
}

// ---- occlusion -------------------------------------------------------------------------------

// The faces in square cells, for walking a straight line through them (Amanatides & Woo).
class FaceGrid {
 public:
  FaceGrid(const std::vector<WallFace>& faces, double cell_m) : faces_(faces), cell_(cell_m) {
    if (faces.empty()) return;
    Vector2d lo = faces.front().a, hi = lo;
    for (const WallFace& f : faces) {
      lo = lo.cwiseMin(f.a).cwiseMin(f.b);
      hi = hi.cwiseMax(f.a).cwiseMax(f.b);
    }
    origin_ = lo - Vector2d::Constant(cell_);
    nx_ = static_cast<int>(std::ceil((hi.x() - origin_.x()) / cell_)) + 1;
    ny_ = static_cast<int>(std::ceil((hi.y() - origin_.y()) / cell_)) + 1;
    cells_.resize(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_));
    for (std::size_t i = 0; i < faces.size(); ++i) {
      const Vector2d a = faces[i].a.cwiseMin(faces[i].b), b = faces[i].a.cwiseMax(faces[i].b);
      const int x0 = cx(a.x()), x1 = cx(b.x()), y0 = cy(a.y()), y1 = cy(b.y());
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) cells_[index(x, y)].push_back(i);
      }
    }
    stamp_.assign(faces.size(), 0);
  }

  // Whether the line from p to q (q excluded) crosses a face other than `skip`.
  bool blocked(const Vector2d& p, const Vector2d& q, std::size_t skip) {
    if (cells_.empty()) return false;
    const Vector2d r = q - p;
    const double len = r.norm();
    if (len <= 0.0) return false;
    const double t_end = 1.0 - kSameM / len;
    // Clip to the grid.
    double t0 = 0.0, t1 = 1.0;
    const Vector2d top =
        origin_ + Vector2d(static_cast<double>(nx_) * cell_, static_cast<double>(ny_) * cell_);
    for (int k = 0; k < 2; ++k) {
      if (std::abs(r[k]) < 1e-15) {
        if (p[k] < origin_[k] || p[k] > top[k]) return false;
        continue;
      }
      double a = (origin_[k] - p[k]) / r[k], b = (top[k] - p[k]) / r[k];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
    }
    if (t0 > t1) return false;
    ++query_;
    const Vector2d s = p + r * t0;
    int x = std::clamp(cx(s.x()), 0, nx_ - 1), y = std::clamp(cy(s.y()), 0, ny_ - 1);
    const int step_x = r.x() > 0 ? 1 : -1, step_y = r.y() > 0 ? 1 : -1;
    const double inf = std::numeric_limits<double>::infinity();
    const auto first = [&](int c, int step, int k) {
      if (std::abs(r[k]) < 1e-15) return inf;
      const double edge = origin_[k] + static_cast<double>(c + (step > 0 ? 1 : 0)) * cell_;
      return (edge - p[k]) / r[k];
    };
    double t_max_x = first(x, step_x, 0), t_max_y = first(y, step_y, 1);
    const double dt_x = std::abs(r.x()) < 1e-15 ? inf : cell_ / std::abs(r.x());
    const double dt_y = std::abs(r.y()) < 1e-15 ? inf : cell_ / std::abs(r.y());
    for (;;) {
      for (std::size_t i : cells_[index(x, y)]) {
        if (i == skip || stamp_[i] == query_) continue;
        stamp_[i] = query_;
        if (crosses(p, r, t_end, faces_[i])) return true;
      }
      if (t_max_x < t_max_y) {
        if (t_max_x > t1) break;
        x += step_x;
        t_max_x += dt_x;
      } else {
        if (t_max_y > t1) break;
        y += step_y;
        t_max_y += dt_y;
      }
      if (x < 0 || x >= nx_ || y < 0 || y >= ny_) break;
    }
    return false;
  }

 private:
  static bool crosses(const Vector2d& p, const Vector2d& r, double t_end, const WallFace& f) {
    const Vector2d s = f.b - f.a;
    const double den = cross(r, s);
    if (std::abs(den) <= 1e-12 * r.norm() * s.norm()) return false;  // parallel
    const Vector2d ap = f.a - p;
    const double t = cross(ap, s) / den;
    const double u = cross(ap, r) / den;
    return t >= 0.0 && t < t_end && u >= -1e-9 && u <= 1.0 + 1e-9;
  }
  int cx(double x) const { return static_cast<int>(std::floor((x - origin_.x()) / cell_)); }
  int cy(double y) const { return static_cast<int>(std::floor((y - origin_.y()) / cell_)); }
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(x);
  }

  const std::vector<WallFace>& faces_;
  double cell_;
  Vector2d origin_ = Vector2d::Zero();
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<std::size_t>> cells_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t query_ = 0;
};

// ---- scoring helpers -------------------------------------------------------------------------

// How many equal bins of at most step_m a length is sampled in (at least one).
int bins(double length_m, double step_m) {
  return std::max(1, static_cast<int>(std::ceil(length_m / step_m - 1e-9)));
}

double yaw_of(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  return std::atan2(r(1, 0), r(0, 0));
}

struct MapLine {
  Vector2d origin, d, n;
  double s0, s1;
};

MapLine map_line(const core::map2d::MapFeature& f) {
  const Vector2d d(std::cos(f.frame.yaw), std::sin(f.frame.yaw));
  return {f.frame.t(), d, Vector2d(-d.y(), d.x()), std::min(f.s0, f.s1), std::max(f.s0, f.s1)};
}

struct ErrorSums {
  std::size_t count = 0;
  double sum2_m = 0.0, max_m = 0.0, sum2_yaw = 0.0, last_m = 0.0, last_yaw = 0.0;
  void add(const Pose2& truth, const Pose2& estimate) {
    const double e = (truth.t() - estimate.t()).norm();
    const double yaw = core::map2d::wrap_angle(truth.yaw - estimate.yaw);
    ++count;
    sum2_m += e * e;
    max_m = std::max(max_m, e);
    sum2_yaw += yaw * yaw;
    last_m = e;
    last_yaw = yaw;
  }
  PathErrors result() const {
    PathErrors p;
    p.count = count;
    if (count == 0) return p;
    const auto n = static_cast<double>(count);
    p.rms_m = std::sqrt(sum2_m / n);
    p.max_m = max_m;
    p.yaw_rms_rad = std::sqrt(sum2_yaw / n);
    p.final_m = last_m;
    p.final_yaw_rad = last_yaw;
    return p;
  }
};

// eᵀ P⁻¹ e with x_true = x_est ⊕ e; nullopt when P is not positive definite.
std::optional<double> nees(const Pose2& truth, const Pose2& estimate, const Eigen::Matrix3d& cov) {
  if (!cov.allFinite()) return std::nullopt;
  const Pose2 e = estimate.inverse() * truth;
  const Eigen::Vector3d v(e.x, e.y, e.yaw);
  const Eigen::LLT<Eigen::Matrix3d> llt(0.5 * (cov + cov.transpose()));
  if (llt.info() != Eigen::Success) return std::nullopt;
  const double value = v.dot(llt.solve(v));
  if (!std::isfinite(value) || value < 0.0) return std::nullopt;
  return value;
}

}  // namespace

// ---- public ----------------------------------------------------------------------------------

core::Expected<TrueWalls> parse_walls_json(std::string_view text,
                                           const std::string& name_for_errors) {
  const std::string& name = name_for_errors;
  Json doc;
  try {
    doc = Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    std::string why = e.what();
    if (const std::size_t at = why.find("] ");
        why.rfind("[json.exception", 0) == 0 && at != why.npos) {
      why = why.substr(at + 2);
    }
    return core::make_error(ErrorCode::kParse, name + ": not JSON: " + why);
  }
  if (!doc.is_object()) return core::make_error(ErrorCode::kParse, name + ": not a JSON object");
  WallsReader r(name);
  TrueWalls out;
  std::string format;
  double version = 1.0;
  if (!r.text(doc, "format", "", format, true) || !r.number(doc, "version", "", version, false) ||
      !r.text(doc, "world", "", out.world, false)) {
    return core::make_error(ErrorCode::kParse, r.error());
  }
  if (format != "yawscan-walls") {
    return core::make_error(ErrorCode::kParse, name + ": format is \"" + format +
                                                   "\", not \"yawscan-walls\" (not a walls.json)");
  }
  if (version != 1.0) {
    return core::make_error(ErrorCode::kParse,
                            name + ": version " + Json(version).dump() + " is not supported (1)");
  }
  const Json* walls = r.array(doc, "walls", "", true);
  if (walls == nullptr) return core::make_error(ErrorCode::kParse, r.error());
  for (std::size_t i = 0; i < walls->size(); ++i) {
    TrueWall w;
    if (!read_wall(r, (*walls)[i], i, w)) return core::make_error(ErrorCode::kParse, r.error());
    out.walls.push_back(std::move(w));
  }
  return out;
}

std::vector<WallFace> wall_faces(const TrueWalls& walls, const WallFaceOptions& options) {
  std::vector<Box> boxes;
  std::vector<RawFace> raw;
  for (std::size_t wi = 0; wi < walls.walls.size(); ++wi) {
    const TrueWall& w = walls.walls[wi];
    if (options.scan_height_m) {
      const double z = *options.scan_height_m - w.base_z_m;
      if (!(0.0 < z && z < w.height_m)) continue;
    }
    const double h = 0.5 * w.thickness_m;
    for (const WallSegment& piece : solid_pieces(w, options)) {
      const Vector2d d = (piece.to - piece.from).normalized();
      const Vector2d n(-d.y(), d.x());
      const bool joint_a = is_joint(w, piece.from), joint_b = is_joint(w, piece.to);
      Box box;
      box.a = piece.from - d * (joint_a ? h : 0.0);
      box.b = piece.to + d * (joint_b ? h : 0.0);
      box.d = d;
      box.n = n;
      box.length = (box.b - box.a).norm();
      box.half_t = h;
      const std::size_t bi = boxes.size();
      boxes.push_back(box);
      raw.push_back({{box.a + n * h, box.b + n * h, n, wi, false}, bi});
      raw.push_back({{box.b - n * h, box.a - n * h, -n, wi, false}, bi});
      if (h > kSameM) {
        if (!joint_a) raw.push_back({{box.a - n * h, box.a + n * h, -d, wi, true}, bi});
        if (!joint_b) raw.push_back({{box.b + n * h, box.b - n * h, d, wi, true}, bi});
      }
    }
  }
  std::vector<WallFace> faces;
  for (const RawFace& rf : raw) {
    std::vector<std::pair<double, double>> keep{{0.0, 1.0}};
    for (std::size_t bj = 0; bj < boxes.size() && !keep.empty(); ++bj) {
      if (bj == rf.box) continue;
      const auto cut = inside(rf.face.a, rf.face.b, boxes[bj]);
      if (!cut) continue;
      std::vector<std::pair<double, double>> next;
      for (const auto& [lo, hi] : keep) {
        if (cut->second <= lo || cut->first >= hi) {
          next.emplace_back(lo, hi);
          continue;
        }
        if (cut->first > lo) next.emplace_back(lo, cut->first);
        if (cut->second < hi) next.emplace_back(cut->second, hi);
      }
      keep = std::move(next);
    }
    const Vector2d ab = rf.face.b - rf.face.a;
    for (const auto& [lo, hi] : keep) {
      if ((hi - lo) * ab.norm() < kSameM) continue;
      WallFace f = rf.face;
      f.a = rf.face.a + ab * lo;
      f.b = rf.face.a + ab * hi;
      faces.push_back(f);
    }
  }
  join_in_line(faces);
  return faces;
}

core::Expected<Map2dTruth> load_map2d_truth(const std::string& dir, bool with_mesh) {
  Map2dTruth truth;
  const std::string walls_path = dir + "/walls.json";
  auto walls_text = drivers::read_file(walls_path);
  if (!walls_text) return tl::unexpected(walls_text.error());
  auto walls = parse_walls_json(*walls_text, walls_path);
  if (!walls) return tl::unexpected(walls.error());
  truth.walls = std::move(*walls);

  const std::string trajectory_path = dir + "/trajectory.csv";
  auto trajectory_text = drivers::read_file(trajectory_path);
  if (!trajectory_text) return tl::unexpected(trajectory_text.error());
  auto trajectory = parse_trajectory_csv(*trajectory_text, trajectory_path);
  if (!trajectory) return tl::unexpected(trajectory.error());
  truth.trajectory = std::move(*trajectory);

  if (!with_mesh) return truth;
  const std::string mesh_path = dir + "/world_mesh.ply";
  auto mesh_text = read_optional(mesh_path);
  if (!mesh_text) return tl::unexpected(mesh_text.error());
  if (*mesh_text) {
    auto mesh = parse_world_mesh_ply(**mesh_text, mesh_path);
    if (!mesh) return tl::unexpected(mesh.error());
    truth.mesh = std::move(mesh->triangles);
  }
  return truth;
}

Map2dEvaluator::Map2dEvaluator(Map2dTruth truth, Map2dEvalConfig config)
    : config_(config), truth_(std::move(truth)) {
  config_.sample_step_m = std::max(config_.sample_step_m, 1e-3);
  faces_ = wall_faces(truth_.walls, {config_.scan_height_m, false});
  spurious_faces_ = wall_faces(truth_.walls, {config_.scan_height_m, true});
  observable_m_.assign(faces_.size(), 0.0);

  // Viewpoints: one every viewpoint_step_m of the true base path, the first and the last.
  const auto& samples = truth_.trajectory.samples();
  double travelled = 0.0;
  bool scanner_known = true;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Vector2d p = samples[i].base.translation.head<2>();
    if (i > 0) travelled += (p - samples[i - 1].base.translation.head<2>()).norm();
    if (viewpoints_.empty() || travelled >= config_.viewpoint_step_m || i + 1 == samples.size()) {
      if (viewpoints_.empty() || (p - viewpoints_.back()).norm() > 0.0) {
        viewpoints_.push_back(p);
        scanners_.push_back(samples[i].scanner);
        base_z_.push_back(samples[i].base.translation.z());
        scanner_known = scanner_known && samples[i].scanner.allFinite();
      }
      travelled = 0.0;
    }
  }
  if (viewpoints_.empty()) return;

  // In 3D within the band: the world's surfaces, once, in a hierarchy for the segment tests.
  occlusion_ = config_.occlusion && !truth_.mesh.empty() && scanner_known &&
               config_.band_heights > 0 && std::isfinite(config_.band_min_z_m) &&
               std::isfinite(config_.band_max_z_m) && config_.band_max_z_m >= config_.band_min_z_m;
  std::optional<SurfaceDistance> surfaces;
  if (occlusion_) surfaces.emplace(truth_.mesh);
  const int heights = std::max(config_.band_heights, 1);
  // From viewpoint v, face `wall`'s sample s at `heights` heights evenly from the band's bottom to
  // its top (both included), the band cut to the wall's own height.
  const auto in_band_from = [&](std::size_t v, const Vector2d& s, const TrueWall& wall) {
    const double lo = std::max(base_z_[v] + config_.band_min_z_m, wall.base_z_m);
    const double hi = std::min(base_z_[v] + config_.band_max_z_m, wall.base_z_m + wall.height_m);
    if (!(hi >= lo)) return false;
    for (int k = 0; k < heights; ++k) {
      const double z =
          heights == 1 ? 0.5 * (lo + hi)
                       : lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(heights - 1);
      if (!surfaces->segment_hits(scanners_[v], {s.x(), s.y(), z}, config_.occlusion_margin_m)) {
        return true;
      }
    }
    return false;
  };

  FaceGrid grid(faces_, 0.5);
  const double r2 = config_.max_range_m * config_.max_range_m;
  for (std::size_t fi = 0; fi < faces_.size(); ++fi) {
    const WallFace& f = faces_[fi];
    if (f.reveal) continue;
    const int n = bins(f.length(), config_.sample_step_m);
    const auto n_d = static_cast<double>(n);
    const double w = f.length() / n_d;
    // The viewpoints that saw the previous sample (in plan; in the band): likely to see this one.
    std::size_t last = 0, last_in_band = 0;
    for (int k = 0; k < n; ++k) {
      const Vector2d s = f.a + (f.b - f.a) * ((static_cast<double>(k) + 0.5) / n_d);
      const auto sees = [&](std::size_t v) {
        const Vector2d to_v = viewpoints_[v] - s;
        return to_v.dot(f.normal) > 1e-9 && to_v.squaredNorm() <= r2 &&
               !grid.blocked(viewpoints_[v], s, fi);
      };
      bool seen = sees(last);
      for (std::size_t v = 0; v < viewpoints_.size() && !seen; ++v) {
        if (v != last && sees(v)) {
          seen = true;
          last = v;
        }
      }
      if (!seen) continue;
      bool in_band = true;
      if (occlusion_) {
        const TrueWall& wall = truth_.walls.walls.at(f.wall);
        in_band = sees(last_in_band) && in_band_from(last_in_band, s, wall);
        for (std::size_t v = 0; v < viewpoints_.size() && !in_band; ++v) {
          if (v != last_in_band && sees(v) && in_band_from(v, s, wall)) {
            in_band = true;
            last_in_band = v;
          }
        }
      }
      observable_.push_back({s, w, fi, in_band});
      observable_walls_only_m_ += w;
      if (!in_band) continue;
      observable_m_[fi] += w;
      observable_total_m_ += w;
    }
  }
}

core::Expected<Map2dEval> Map2dEvaluator::evaluate(const core::map2d::LineMap& map) const {
  if (truth_.trajectory.empty()) {
    return core::make_error(ErrorCode::kInvalidArgument,
                            "the ground truth has no trajectory (trajectory.csv has no rows): "
                            "observability and the path errors need it");
  }
  Map2dEval e;
  e.world = truth_.walls.world;
  e.path_poses = map.path.size();

  // The true pose at every path pose within the trajectory.
  struct Scored {
    const core::map2d::PathPose* pose;
    Pose2 truth;
  };
  std::vector<Scored> scored;
  for (const core::map2d::PathPose& p : map.path) {
    const auto t = truth_.trajectory.base_pose_at(p.time);
    if (!t) continue;
    scored.push_back({&p, {t->translation.x(), t->translation.y(), yaw_of(t->rotation)}});
  }
  e.path_poses_scored = scored.size();

  Pose2 anchor, anchor_odometry;
  if (config_.anchor) {
    if (scored.empty()) {
      const auto& s = truth_.trajectory.samples();
      char span[96];
      std::snprintf(span, sizeof span, "%.3f .. %.3f s",
                    core::to_seconds(s.front().time.time_since_epoch()),
                    core::to_seconds(s.back().time.time_since_epoch()));
      return core::make_error(
          ErrorCode::kInvalidArgument,
          std::string(map.path.empty() ? "the map has no path"
                                       : "no path pose lies within the trajectory (mono_s ") +
              (map.path.empty() ? "" : span + std::string(")")) +
              ", so the map cannot be anchored (without anchoring it is scored as stored)");
    }
    anchor = scored.front().truth * scored.front().pose->estimate.inverse();
    anchor_odometry = scored.front().truth * scored.front().pose->odometry.inverse();
    e.anchored = true;
    e.anchor = anchor;
  }

  // The map's segments in the world frame.
  std::vector<MapLine> lines;
  lines.reserve(map.features.size());
  for (const core::map2d::MapFeature& f : map.features) {
    core::map2d::MapFeature g = f;
    g.frame = anchor * f.frame;
    lines.push_back(map_line(g));
    const MapLine& l = lines.back();
    e.segments.push_back({l.origin + l.d * l.s0, l.origin + l.d * l.s1});
  }
  e.features = lines.size();
  e.endpoints = 2 * lines.size();

  // Coverage.
  e.observable_length_m = observable_total_m_;
  e.occlusion = occlusion_;
  e.observable_walls_only_length_m = observable_walls_only_m_;
  double covered_walls_only_m = 0.0;
  const double cos_tol = std::cos(config_.tolerance_deg * std::numbers::pi / 180.0);
  e.wall_samples.reserve(observable_.size());
  for (const Sample& s : observable_) {
    const WallFace& f = faces_[s.face];
    const Vector2d u = (f.b - f.a).normalized();
    const bool covered = std::any_of(lines.begin(), lines.end(), [&](const MapLine& l) {
      if (std::abs(u.dot(l.d)) < cos_tol) return false;
      const Vector2d q = s.p - l.origin;
      if (std::abs(q.dot(l.n)) > config_.tolerance_m) return false;
      const double along = q.dot(l.d);
      return along >= l.s0 && along <= l.s1;
    });
    if (covered) covered_walls_only_m += s.weight_m;
    if (!s.in_band) continue;
    if (covered) e.covered_length_m += s.weight_m;
    e.wall_samples.push_back({s.p, covered});
  }
  e.coverage = e.observable_length_m > 0.0 ? e.covered_length_m / e.observable_length_m : 0.0;
  e.coverage_walls_only = e.observable_walls_only_length_m > 0.0
                              ? covered_walls_only_m / e.observable_walls_only_length_m
                              : 0.0;

  // Spurious length.
  const double cos_spurious = std::cos(config_.spurious_tolerance_deg * std::numbers::pi / 180.0);
  const double margin = config_.spurious_tolerance_m;
  for (const MapLine& l : lines) {
    const double length = l.s1 - l.s0;
    if (!(length > 0.0)) continue;
    e.map_length_m += length;
    const int n = bins(length, config_.sample_step_m);
    const double w = length / static_cast<double>(n);
    for (int k = 0; k < n; ++k) {
      const Vector2d p = l.origin + l.d * (l.s0 + (static_cast<double>(k) + 0.5) * w);
      const bool matched =
          std::any_of(spurious_faces_.begin(), spurious_faces_.end(), [&](const WallFace& f) {
            const double len = f.length();
            if (len <= 0.0) return false;
            const Vector2d u = (f.b - f.a) / len;
            if (std::abs(u.dot(l.d)) < cos_spurious) return false;
            const Vector2d q = p - f.a;
            if (std::abs(q.dot(f.normal)) > margin) return false;
            const double along = q.dot(u);
            return along >= -margin && along <= len + margin;
          });
      if (!matched) e.spurious_length_m += w;
      e.map_samples.push_back({p, matched});
    }
  }
  e.spurious = e.map_length_m > 0.0 ? e.spurious_length_m / e.map_length_m : 0.0;

  // Endpoint errors.
  std::vector<float> endpoint_errors;
  for (const MapLine& l : lines) {
    for (const double s : {l.s0, l.s1}) {
      const Vector2d p = l.origin + l.d * s;
      double best = std::numeric_limits<double>::infinity();
      for (const WallFace& f : faces_) {
        best = std::min({best, (p - f.a).norm(), (p - f.b).norm()});
      }
      if (best <= config_.endpoint_radius_m) endpoint_errors.push_back(static_cast<float>(best));
    }
  }
  e.endpoint_errors = summarize(std::move(endpoint_errors), config_.tolerance_m);

  // The path: errors and NEES.
  ErrorSums slam, odometry;
  double nees_sum = 0.0;
  std::size_t within = 0;
  for (const Scored& s : scored) {
    const Pose2 estimate = anchor * s.pose->estimate;
    slam.add(s.truth, estimate);
    odometry.add(s.truth, anchor_odometry * s.pose->odometry);
    const auto v = nees(s.truth, estimate, s.pose->cov);
    if (v) {
      ++e.nees_poses;
      nees_sum += *v;
      within += *v <= kNees95Bound3Dof ? 1u : 0u;
    }
    if (&s == &scored.back()) e.final_nees = v;
  }
  e.slam = slam.result();
  e.odometry = odometry.result();
  e.consistent = e.final_nees && *e.final_nees <= kNees95Bound3Dof;
  if (e.nees_poses > 0) {
    e.nees_mean = nees_sum / static_cast<double>(e.nees_poses);
    e.nees_within_bound = static_cast<double>(within) / static_cast<double>(e.nees_poses);
  }
  return e;
}

std::vector<Map2dReportItem> map2d_report(const Map2dEval& e) {
  constexpr double kDeg = 180.0 / std::numbers::pi;
  std::vector<Map2dReportItem> r;
  const auto number = [&r](std::string key, std::optional<double> v) {
    r.push_back({std::move(key), v});
  };
  const auto count = [&r](std::string key, std::size_t v) { r.push_back({std::move(key), v}); };
  const auto when = [](bool ok, double x) { return ok ? std::optional<double>(x) : std::nullopt; };
  r.push_back({"world", e.world});
  count("features", e.features);
  number("map_length_m", e.map_length_m);
  number("observable_length_m", e.observable_length_m);
  number("covered_length_m", e.covered_length_m);
  number("coverage", when(e.observable_length_m > 0.0, e.coverage));
  r.push_back({"occlusion", e.occlusion});
  number("observable_walls_only_length_m", e.observable_walls_only_length_m);
  number("coverage_walls_only",
         when(e.observable_walls_only_length_m > 0.0, e.coverage_walls_only));
  number("spurious_length_m", e.spurious_length_m);
  number("spurious", when(e.map_length_m > 0.0, e.spurious));
  const DistanceStats& ep = e.endpoint_errors;
  count("endpoints", e.endpoints);
  count("endpoints_near_corners", ep.count);
  number("endpoint_mean_m", when(ep.count > 0, ep.mean_m));
  number("endpoint_p95_m", when(ep.count > 0, ep.p95_m));
  number("endpoint_max_m", when(ep.count > 0, ep.max_m));
  r.push_back({"anchored", e.anchored});
  count("path_poses", e.path_poses);
  count("path_poses_scored", e.path_poses_scored);
  const std::pair<const char*, const PathErrors*> paths[] = {{"slam", &e.slam},
                                                             {"odometry", &e.odometry}};
  for (const auto& [name, p] : paths) {
    const bool ok = p->count > 0;
    const std::string key = name;
    number(key + "_rms_m", when(ok, p->rms_m));
    number(key + "_max_m", when(ok, p->max_m));
    number(key + "_final_m", when(ok, p->final_m));
    number(key + "_yaw_rms_deg", when(ok, p->yaw_rms_rad * kDeg));
    number(key + "_final_yaw_deg", when(ok, p->final_yaw_rad * kDeg));
  }
  number("final_nees", e.final_nees);
  number("nees_bound_95", kNees95Bound3Dof);
  r.push_back({"consistent", e.consistent});
  number("nees_mean", e.nees_mean);
  count("nees_poses", e.nees_poses);
  number("nees_within_bound", when(e.nees_poses > 0, e.nees_within_bound));
  return r;
}

}  // namespace yawscan::eval
