// Ground-truth readers (see header): a line cursor and token splitting shared by the PLY and CSV
// parsers; every refusal names the file, the line and the reason.
#include "yawscan/eval/truth_files.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>

#include "yawscan/drivers/file_io.hpp"

namespace yawscan::eval {

namespace {

using core::ErrorCode;

// Lines of a text, '\n' or "\r\n" terminated; the last one may lack its terminator.
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {}

  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t nl = text_.find('\n', pos_);
    const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
    line = text_.substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end + 1;
    ++number_;
    return true;
  }
  std::size_t number() const { return number_; }  // of the line next() returned last

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t number_ = 0;
};

bool is_blank(std::string_view s) { return s.find_first_not_of(" \t") == std::string_view::npos; }

std::string_view trim(std::string_view s) {
  const std::size_t b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const std::size_t e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// Whitespace-separated tokens into `out` (reused: no allocation once it is large enough).
void split_words(std::string_view s, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    if (i >= s.size()) break;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    out.push_back(s.substr(i, j - i));
    i = j;
  }
}

void split_csv(std::string_view s, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (true) {
    const std::size_t comma = s.find(',', i);
    out.push_back(trim(s.substr(i, comma == std::string_view::npos ? s.npos : comma - i)));
    if (comma == std::string_view::npos) break;
    i = comma + 1;
  }
}

// A token for a message: quoted, at most 32 characters.
std::string quoted(std::string_view s) {
  if (s.size() > 32) return "'" + std::string(s.substr(0, 29)) + "...'";
  return "'" + std::string(s) + "'";
}

tl::unexpected<core::Error> parse_error(const std::string& name, std::size_t line,
                                        const std::string& reason) {
  return core::make_error(ErrorCode::kParse, name + ":" + std::to_string(line) + ": " + reason);
}

std::optional<double> to_double(std::string_view s) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

template <class Int>
std::optional<Int> to_integer(std::string_view s) {
  Int v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

std::size_t count_lines(std::string_view text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
}

// --- world_mesh.ply -----------------------------------------------------------------------

bool is_ply_type(std::string_view t) {
  for (const char* k :
       {"char", "uchar", "short", "ushort", "int", "uint", "float", "double", "int8", "uint8",
        "int16", "uint16", "int32", "uint32", "float32", "float64"}) {
    if (t == k) return true;
  }
  return false;
}

bool is_integer_type(std::string_view t) {
  return is_ply_type(t) && t != "float" && t != "double" && t != "float32" && t != "float64";
}

struct PlyProperty {
  std::string name;
  bool list = false;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  int index_of(std::string_view n) const {
    for (std::size_t i = 0; i < properties.size(); ++i) {
      if (properties[i].name == n) return static_cast<int>(i);
    }
    return -1;
  }
};

}  // namespace

core::Expected<TruthMesh> parse_world_mesh_ply(std::string_view text,
                                               const std::string& name_for_errors) {
  const std::string& name = name_for_errors;
  Lines lines(text);
  std::string_view line;
  std::vector<std::string_view> w;
  TruthMesh mesh;

  if (!lines.next(line) || trim(line) != "ply") {
    return parse_error(name, 1, "not a PLY file (the first line is not 'ply')");
  }
  if (!lines.next(line)) return parse_error(name, 2, "the file ends inside the header");
  split_words(line, w);
  if (w.size() != 3 || w[0] != "format" || w[1] != "ascii" || w[2] != "1.0") {
    return parse_error(name, lines.number(),
                       "only 'format ascii 1.0' is read, not " + quoted(trim(line)));
  }
  std::vector<PlyElement> elements;
  bool ended = false;
  while (!ended && lines.next(line)) {
    split_words(line, w);
    if (w.empty()) continue;
    if (w[0] == "comment") {
      // `comment material K NAME`, K counting up from 0 (anything else is just a comment).
      if (w.size() >= 4 && w[1] == "material" &&
          to_integer<std::size_t>(w[2]) == mesh.material_names.size()) {
        const std::size_t at = static_cast<std::size_t>(w[3].data() - line.data());
        mesh.material_names.emplace_back(trim(line.substr(at)));
      }
    } else if (w[0] == "obj_info") {
      continue;
    } else if (w[0] == "element") {
      if (w.size() != 3) return parse_error(name, lines.number(), "expected 'element NAME COUNT'");
      const std::string_view expected = elements.empty() ? "vertex" : "face";
      if (elements.size() >= 2 || w[1] != expected) {
        return parse_error(name, lines.number(),
                           "element " + quoted(w[1]) + " where world_mesh.ply has '" +
                               std::string(elements.size() >= 2 ? "end_header" : expected) +
                               "' (the elements are vertex, then face)");
      }
      const auto count = to_integer<std::uint64_t>(w[2]);
      if (!count) {
        return parse_error(name, lines.number(),
                           "element count " + quoted(w[2]) + " is not a non-negative integer");
      }
      elements.push_back({std::string(w[1]), *count, {}});
    } else if (w[0] == "property") {
      if (elements.empty()) {
        return parse_error(name, lines.number(), "a property before any element");
      }
      PlyElement& e = elements.back();
      if (w.size() == 5 && w[1] == "list") {
        if (e.name != "face" || !is_integer_type(w[2]) || !is_integer_type(w[3])) {
          return parse_error(name, lines.number(),
                             "only the face element has a list, of integer counts and indices");
        }
        if (w[4] != "vertex_indices" && w[4] != "vertex_index") {
          return parse_error(name, lines.number(),
                             "the face list is 'vertex_indices', not " + quoted(w[4]));
        }
        e.properties.push_back({"vertex_indices", true});
      } else if (w.size() == 3 && is_ply_type(w[1])) {
        if ((w[2] == "material" || w[2] == "object") && !is_integer_type(w[1])) {
          return parse_error(name, lines.number(), std::string(w[2]) + " must be an integer");
        }
        e.properties.push_back({std::string(w[2]), false});
      } else {
        return parse_error(name, lines.number(),
                           "expected 'property TYPE NAME' or 'property list TYPE TYPE NAME', not " +
                               quoted(trim(line)));
      }
      if (e.index_of(e.properties.back().name) != static_cast<int>(e.properties.size()) - 1) {
        return parse_error(name, lines.number(),
                           "property " + quoted(e.properties.back().name) + " appears twice");
      }
    } else if (w[0] == "end_header" && w.size() == 1) {
      ended = true;
    } else {
      return parse_error(name, lines.number(), "unexpected header line " + quoted(trim(line)));
    }
  }
  if (!ended) return parse_error(name, lines.number(), "the header has no end_header");
  if (elements.size() != 2) {
    return parse_error(name, lines.number(), "the header lacks the face element");
  }
  const PlyElement& ve = elements[0];
  const PlyElement& fe = elements[1];
  const int ix = ve.index_of("x"), iy = ve.index_of("y"), iz = ve.index_of("z");
  if (ix < 0 || iy < 0 || iz < 0) {
    return parse_error(name, lines.number(), "the vertex element lacks x, y or z");
  }
  const int ilist = fe.index_of("vertex_indices");
  if (ilist < 0) {
    return parse_error(name, lines.number(), "the face element lacks its vertex_indices list");
  }
  const int imat = fe.index_of("material");
  const int iobj = fe.index_of("object");

  // Vertices: storage grows with the lines actually read, never with the declared count.
  std::vector<Eigen::Vector3d> vertices;
  vertices.reserve(
      static_cast<std::size_t>(std::min<std::uint64_t>(ve.count, text.size() / 6 + 1)));
  for (std::uint64_t k = 0; k < ve.count; ++k) {
    if (!lines.next(line)) {
      return parse_error(name, lines.number() + 1,
                         "the file ends after " + std::to_string(k) + " of " +
                             std::to_string(ve.count) + " vertices");
    }
    split_words(line, w);
    if (w.size() != ve.properties.size()) {
      return parse_error(name, lines.number(),
                         "a vertex has " + std::to_string(ve.properties.size()) +
                             " values, this line " + std::to_string(w.size()));
    }
    Eigen::Vector3d v;
    for (std::size_t p = 0; p < w.size(); ++p) {
      const auto d = to_double(w[p]);
      if (!d) return parse_error(name, lines.number(), quoted(w[p]) + " is not a finite number");
      const int pi = static_cast<int>(p);
      if (pi == ix) v.x() = *d;
      if (pi == iy) v.y() = *d;
      if (pi == iz) v.z() = *d;
    }
    vertices.push_back(v);
  }

  const std::size_t face_guess =
      static_cast<std::size_t>(std::min<std::uint64_t>(fe.count, text.size() / 8 + 1));
  mesh.triangles.reserve(face_guess);
  mesh.material.reserve(face_guess);
  mesh.object.reserve(face_guess);
  std::vector<std::uint32_t> corner;
  for (std::uint64_t k = 0; k < fe.count; ++k) {
    if (!lines.next(line)) {
      return parse_error(name, lines.number() + 1,
                         "the file ends after " + std::to_string(k) + " of " +
                             std::to_string(fe.count) + " faces");
    }
    split_words(line, w);
    std::size_t t = 0;  // next token
    int material = 0;
    std::uint32_t object = 0;
    corner.clear();
    for (std::size_t p = 0; p < fe.properties.size(); ++p) {
      const int pi = static_cast<int>(p);
      if (t >= w.size()) return parse_error(name, lines.number(), "the face line is incomplete");
      if (pi == ilist) {
        const auto n = to_integer<std::size_t>(w[t]);
        if (!n || *n < 3) {
          return parse_error(name, lines.number(),
                             "a face has 3 or more vertices, not " + quoted(w[t]));
        }
        ++t;
        if (*n > w.size() - t) {
          return parse_error(name, lines.number(),
                             "the face lists " + std::to_string(*n) + " vertices but has only " +
                                 std::to_string(w.size() - t) + " values after the count");
        }
        for (std::size_t c = 0; c < *n; ++c, ++t) {
          const auto idx = to_integer<std::uint32_t>(w[t]);
          if (!idx || *idx >= vertices.size()) {
            return parse_error(name, lines.number(),
                               "vertex index " + quoted(w[t]) + " is not in [0, " +
                                   std::to_string(vertices.size()) + ")");
          }
          corner.push_back(*idx);
        }
      } else if (pi == imat) {
        const auto m = to_integer<int>(w[t]);
        if (!m)
          return parse_error(name, lines.number(), "material " + quoted(w[t]) + " is not an int");
        material = *m;
        ++t;
      } else if (pi == iobj) {
        const auto o = to_integer<std::uint32_t>(w[t]);
        if (!o)
          return parse_error(name, lines.number(), "object " + quoted(w[t]) + " is not a uint");
        object = *o;
        ++t;
      } else {
        if (!to_double(w[t])) {
          return parse_error(name, lines.number(), quoted(w[t]) + " is not a finite number");
        }
        ++t;
      }
    }
    if (t != w.size()) {
      return parse_error(name, lines.number(),
                         std::to_string(w.size() - t) + " values too many on a face line");
    }
    for (std::size_t c = 1; c + 1 < corner.size(); ++c) {  // a fan for polygons
      mesh.triangles.push_back({vertices[corner[0]], vertices[corner[c]], vertices[corner[c + 1]]});
      mesh.material.push_back(material);
      mesh.object.push_back(object);
    }
  }
  while (lines.next(line)) {
    if (!is_blank(line)) {
      return parse_error(name, lines.number(), "data after the last face: " + quoted(trim(line)));
    }
  }
  return mesh;
}

// --- CSV files ----------------------------------------------------------------------------

namespace {

// The header line: the index of every wanted column, or an error naming the first missing one.
// The header's index of every wanted column (an error when one is missing), then of every
// optional one (npos when missing).
core::Expected<std::vector<std::size_t>> csv_columns(
    Lines& lines, const std::string& name, std::initializer_list<const char*> wanted,
    std::size_t& columns, std::initializer_list<const char*> optional = {}) {
  std::string_view line;
  if (!lines.next(line) || is_blank(line)) {
    return parse_error(name, 1, "expected the header line, found nothing");
  }
  std::vector<std::string_view> h;
  split_csv(line, h);
  columns = h.size();
  std::vector<std::size_t> at;
  for (const char* c : wanted) {
    const auto it = std::find(h.begin(), h.end(), std::string_view(c));
    if (it == h.end()) {
      return parse_error(name, 1, std::string("the header has no column '") + c + "'");
    }
    at.push_back(static_cast<std::size_t>(it - h.begin()));
  }
  for (const char* c : optional) {
    const auto it = std::find(h.begin(), h.end(), std::string_view(c));
    at.push_back(it == h.end() ? std::string_view::npos : static_cast<std::size_t>(it - h.begin()));
  }
  return at;
}

}  // namespace

Trajectory::Trajectory(std::vector<TrajectorySample> samples) : samples_(std::move(samples)) {
  if (samples_.empty()) return;
  // Averaged relative to the first difference so that large mono_s lose no precision.
  const auto diff = [](const TrajectorySample& s) {
    return core::to_seconds(s.time.time_since_epoch()) - s.t.count();
  };
  const double first = diff(samples_.front());
  double sum = 0.0;
  for (const TrajectorySample& s : samples_) sum += diff(s) - first;
  mono_minus_sim_s_ = first + sum / static_cast<double>(samples_.size());
}

std::optional<core::StampedPose> Trajectory::base_pose_at(core::MonoTime t) const {
  if (samples_.empty() || t < samples_.front().time || t > samples_.back().time) {
    return std::nullopt;
  }
  const auto after =
      std::upper_bound(samples_.begin(), samples_.end(), t,
                       [](core::MonoTime v, const TrajectorySample& s) { return v < s.time; });
  if (after == samples_.end()) {
    core::StampedPose p = samples_.back().base;
    p.time = t;
    return p;
  }
  const TrajectorySample& s1 = *after;
  const TrajectorySample& s0 = *(after - 1);
  const double f =
      (static_cast<double>(core::to_ns(t)) - static_cast<double>(core::to_ns(s0.time))) /
      (static_cast<double>(core::to_ns(s1.time)) - static_cast<double>(core::to_ns(s0.time)));
  core::StampedPose p;
  p.time = t;
  p.translation = s0.base.translation + f * (s1.base.translation - s0.base.translation);
  p.rotation = s0.base.rotation.slerp(f, s1.base.rotation).normalized();
  return p;
}

std::optional<SimTime> Trajectory::sim_time_at(core::MonoTime t) const {
  if (samples_.empty()) return std::nullopt;
  return SimTime(core::to_seconds(t.time_since_epoch()) - mono_minus_sim_s_);
}

core::Expected<Trajectory> parse_trajectory_csv(std::string_view text,
                                                const std::string& name_for_errors) {
  const std::string& name = name_for_errors;
  Lines lines(text);
  std::size_t columns = 0;
  auto at = csv_columns(lines, name,
                        {"t_s", "mono_s", "base_x_m", "base_y_m", "base_z_m", "base_roll_rad",
                         "base_pitch_rad", "base_yaw_rad"},
                        columns, {"x_m", "y_m", "z_m"});
  if (!at) return tl::unexpected(at.error());
  static constexpr const char* kNames[] = {"t_s",
                                           "mono_s",
                                           "base_x_m",
                                           "base_y_m",
                                           "base_z_m",
                                           "base_roll_rad",
                                           "base_pitch_rad",
                                           "base_yaw_rad",
                                           "x_m",
                                           "y_m",
                                           "z_m"};
  const auto has = [&](std::size_t c) { return (*at)[c] != std::string_view::npos; };
  const bool has_scanner = has(8) && has(9) && has(10);
  if (!has_scanner && (has(8) || has(9) || has(10))) {
    return parse_error(name, 1, "the header has some of x_m, y_m, z_m but not all three");
  }
  const std::size_t parsed = has_scanner ? 11 : 8;
  std::vector<TrajectorySample> samples;
  samples.reserve(std::min<std::size_t>(count_lines(text), text.size() / 16 + 1));
  std::string_view line;
  std::vector<std::string_view> f;
  while (lines.next(line)) {
    if (is_blank(line)) continue;
    split_csv(line, f);
    if (f.size() != columns) {
      return parse_error(name, lines.number(),
                         "the header has " + std::to_string(columns) + " columns, this row " +
                             std::to_string(f.size()));
    }
    double v[11];
    for (std::size_t c = 0; c < parsed; ++c) {
      const auto d = to_double(f[(*at)[c]]);
      if (!d) {
        return parse_error(
            name, lines.number(),
            std::string(kNames[c]) + " " + quoted(f[(*at)[c]]) + " is not a finite number");
      }
      v[c] = *d;
    }
    if (!(v[1] >= 0.0 && v[1] < 4.6e9)) {  // CLOCK_MONOTONIC; differences fit in int64 ns
      return parse_error(name, lines.number(),
                         "mono_s " + quoted(f[(*at)[1]]) + " is out of range");
    }
    TrajectorySample s;
    s.time = core::mono_from_ns(std::llround(v[1] * 1e9));
    s.t = SimTime(v[0]);
    if (!samples.empty() && s.time <= samples.back().time) {
      return parse_error(name, lines.number(),
                         "mono_s " + quoted(f[(*at)[1]]) + " is not after the previous row's");
    }
    s.base.time = s.time;
    s.base.translation = {v[2], v[3], v[4]};
    s.base.rotation = (Eigen::AngleAxisd(v[7], Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(v[6], Eigen::Vector3d::UnitY()) *
                       Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitX()))
                          .normalized();
    if (has_scanner) s.scanner = {v[8], v[9], v[10]};
    samples.push_back(s);
  }
  return Trajectory(std::move(samples));
}

People::People(std::vector<std::vector<Sample>> tracks) : tracks_(std::move(tracks)) {}

std::optional<Eigen::Vector2d> People::position_at(std::size_t person, SimTime t) const {
  if (person >= tracks_.size() || tracks_[person].empty()) return std::nullopt;
  const std::vector<Sample>& s = tracks_[person];
  const double ts = t.count();
  if (!(ts > s.front().t_s)) return s.front().xy;
  if (!(ts < s.back().t_s)) return s.back().xy;
  const auto after =
      std::upper_bound(s.begin(), s.end(), ts, [](double v, const Sample& x) { return v < x.t_s; });
  const Sample& b = *after;
  const Sample& a = *(after - 1);
  const double f = (ts - a.t_s) / (b.t_s - a.t_s);
  return a.xy + f * (b.xy - a.xy);
}

core::Expected<People> parse_people_csv(std::string_view text, const std::string& name_for_errors) {
  const std::string& name = name_for_errors;
  Lines lines(text);
  std::size_t columns = 0;
  auto at = csv_columns(lines, name, {"t_s", "person", "x_m", "y_m"}, columns);
  if (!at) return tl::unexpected(at.error());
  // Every sample lists every person, so no valid file names a person beyond its line count.
  const std::size_t max_person = count_lines(text);
  std::vector<std::vector<People::Sample>> tracks;
  std::string_view line;
  std::vector<std::string_view> f;
  while (lines.next(line)) {
    if (is_blank(line)) continue;
    split_csv(line, f);
    if (f.size() != columns) {
      return parse_error(name, lines.number(),
                         "the header has " + std::to_string(columns) + " columns, this row " +
                             std::to_string(f.size()));
    }
    const auto person = to_integer<std::size_t>(f[(*at)[1]]);
    if (!person || *person >= max_person) {
      return parse_error(name, lines.number(),
                         "person " + quoted(f[(*at)[1]]) + " is not a person index");
    }
    const auto t = to_double(f[(*at)[0]]);
    const auto x = to_double(f[(*at)[2]]);
    const auto y = to_double(f[(*at)[3]]);
    if (!t || !x || !y) {
      return parse_error(name, lines.number(), "t_s, x_m and y_m must be finite numbers");
    }
    if (*person >= tracks.size()) tracks.resize(*person + 1);
    std::vector<People::Sample>& track = tracks[*person];
    if (!track.empty() && !(*t > track.back().t_s)) {
      return parse_error(name, lines.number(),
                         "t_s " + quoted(f[(*at)[0]]) + " is not after this person's previous");
    }
    track.push_back({*t, {*x, *y}});
  }
  return People(std::move(tracks));
}

// --- the folder -----------------------------------------------------------------------------

core::Expected<std::optional<std::string>> read_optional(const std::string& path) {
  auto text = drivers::read_file(path);
  if (!text) {
    if (text.error().code == ErrorCode::kNotFound) return std::optional<std::string>();
    return tl::unexpected(text.error());
  }
  return std::optional<std::string>(std::move(*text));
}

core::Expected<GroundTruth> load_ground_truth(const std::string& dir) {
  GroundTruth truth;
  const std::string mesh_path = dir + "/world_mesh.ply";
  auto mesh_text = drivers::read_file(mesh_path);
  if (!mesh_text) return tl::unexpected(mesh_text.error());
  auto mesh = parse_world_mesh_ply(*mesh_text, mesh_path);
  if (!mesh) return tl::unexpected(mesh.error());
  truth.mesh = std::move(*mesh);

  const std::string trajectory_path = dir + "/trajectory.csv";
  auto trajectory_text = read_optional(trajectory_path);
  if (!trajectory_text) return tl::unexpected(trajectory_text.error());
  if (*trajectory_text) {
    auto trajectory = parse_trajectory_csv(**trajectory_text, trajectory_path);
    if (!trajectory) return tl::unexpected(trajectory.error());
    truth.trajectory = std::move(*trajectory);
  }

  const std::string people_path = dir + "/people.csv";
  auto people_text = read_optional(people_path);
  if (!people_text) return tl::unexpected(people_text.error());
  if (*people_text) {
    auto people = parse_people_csv(**people_text, people_path);
    if (!people) return tl::unexpected(people.error());
    truth.people = std::move(*people);
  }
  return truth;
}

}  // namespace yawscan::eval
