// PLY codec (see ply.hpp; layout in docs/formats.md).
#include "yawscan/core/formats/ply.hpp"

#include <array>
#include <cmath>

#include "codec_util.hpp"

namespace yawscan::core::formats {

using namespace detail;

namespace {

// ---- The yawscan layout.

// Vertex fields in file order; the targets of the reader.
enum VertexField {
  kX,
  kY,
  kZ,
  kSx,
  kSy,
  kSz,
  kRange,
  kTheta,
  kPhi,
  kIntensity,
  kTime,
  kLine,
  kBeam
};
constexpr std::size_t kVertexFields = 13;
constexpr std::array<std::string_view, kVertexFields> kVertexNames = {
    "x",     "y",   "z",         "sensor_x", "sensor_y", "sensor_z", "range",
    "theta", "phi", "intensity", "time",     "line",     "beam"};
constexpr std::array<std::string_view, kVertexFields> kVertexTypes = {
    "float", "float", "float", "float",  "float", "float", "float",
    "float", "float", "float", "double", "uint",  "ushort"};

enum PoseField { kPTime, kTx, kTy, kTz, kQw, kQx, kQy, kQz };
constexpr std::size_t kPoseFields = 8;
constexpr std::array<std::string_view, kPoseFields> kPoseNames = {"time", "tx", "ty", "tz",
                                                                  "qw",   "qx", "qy", "qz"};

std::string header(const Cloud& c, PlyEncoding encoding) {
  std::string h = "ply\nformat ";
  h += encoding == PlyEncoding::kBinary ? "binary_little_endian" : "ascii";
  h += " 1.0\n";
  append_metadata(h, "comment ", c);
  h += "element vertex ";
  append_uint(h, c.size());
  h += '\n';
  for (std::size_t i = 0; i < kVertexFields; ++i) {
    h.append("property ").append(kVertexTypes[i]).append(" ").append(kVertexNames[i]) += '\n';
  }
  h += "element pose ";
  append_uint(h, c.track.size());
  h += '\n';
  for (auto name : kPoseNames) h.append("property double ").append(name) += '\n';
  h += "end_header\n";
  return h;
}

void append_binary(std::string& out, const Cloud& c) {
  for (std::size_t i = 0; i < c.size(); ++i) {
    for (float v : {c.x[i], c.y[i], c.z[i], c.sx[i], c.sy[i], c.sz[i], c.range_m[i], c.theta_rad[i],
                    c.phi_rad[i], c.intensity[i]}) {
      put_le(out, v);
    }
    put_le(out, ns_to_seconds(c.time_ns[i]));
    put_le(out, c.line[i]);
    put_le(out, c.beam[i]);
  }
  for (const auto& p : c.track) {
    for (double v :
         {ns_to_seconds(to_ns(p.time)), p.translation.x(), p.translation.y(), p.translation.z(),
          p.rotation.w(), p.rotation.x(), p.rotation.y(), p.rotation.z()}) {
      put_le(out, v);
    }
  }
}

void append_ascii(std::string& out, const Cloud& c) {
  for (std::size_t i = 0; i < c.size(); ++i) {
    for (float v : {c.x[i], c.y[i], c.z[i], c.sx[i], c.sy[i], c.sz[i], c.range_m[i], c.theta_rad[i],
                    c.phi_rad[i], c.intensity[i]}) {
      append_float(out, v);
      out += ' ';
    }
    append_seconds(out, c.time_ns[i]);
    out += ' ';
    append_uint(out, c.line[i]);
    out += ' ';
    append_uint(out, c.beam[i]);
    out += '\n';
  }
  for (const auto& p : c.track) {
    append_seconds(out, to_ns(p.time));
    for (double v : {p.translation.x(), p.translation.y(), p.translation.z(), p.rotation.w(),
                     p.rotation.x(), p.rotation.y(), p.rotation.z()}) {
      out += ' ';
      append_double(out, v);
    }
    out += '\n';
  }
}

// ---- The reader.

enum class Format { kAscii, kLittle, kBig };

struct Property {
  std::string name;
  Scalar type = Scalar::kF32;
  bool list = false;
  Scalar count_type = Scalar::kU8;
  int target = -1;  // a VertexField or PoseField, -1: skipped
};

enum class Kind { kOther, kVertex, kPose };

struct Element {
  std::string name;
  Kind kind = Kind::kOther;
  std::uint64_t count = 0;
  std::vector<Property> props;
  std::size_t min_bytes() const {  // binary bytes of one instance, lists empty
    std::size_t n = 0;
    for (const auto& p : props) n += scalar_size(p.list ? p.count_type : p.type);
    return n;
  }
};

struct Header {
  Format format = Format::kAscii;
  std::vector<Element> elements;
  std::size_t data_offset = 0;
  std::size_t lines = 0;  // header lines, for ASCII data line numbers
};

std::optional<Scalar> scalar_named(std::string_view n) {
  if (n == "char" || n == "int8") return Scalar::kI8;
  if (n == "uchar" || n == "uint8") return Scalar::kU8;
  if (n == "short" || n == "int16") return Scalar::kI16;
  if (n == "ushort" || n == "uint16") return Scalar::kU16;
  if (n == "int" || n == "int32") return Scalar::kI32;
  if (n == "uint" || n == "uint32") return Scalar::kU32;
  if (n == "float" || n == "float32") return Scalar::kF32;
  if (n == "double" || n == "float64") return Scalar::kF64;
  return std::nullopt;
}

int target_of(Kind kind, std::string_view name) {
  if (kind == Kind::kVertex) {
    for (std::size_t i = 0; i < kVertexFields; ++i)
      if (kVertexNames[i] == name) return static_cast<int>(i);
  } else if (kind == Kind::kPose) {
    for (std::size_t i = 0; i < kPoseFields; ++i)
      if (kPoseNames[i] == name) return static_cast<int>(i);
  }
  return -1;
}

tl::unexpected<Error> header_error(std::size_t line, const std::string& what) {
  return parse_error("PLY header line " + std::to_string(line) + ": " + what);
}

Expected<Header> parse_header(std::string_view bytes, Cloud& cloud) {
  Header h;
  MetadataState meta;
  bool have_format = false;
  std::size_t pos = 0;
  for (std::size_t n = 1;; ++n) {
    const std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) {
      return parse_error(n == 1 ? "not a PLY file (no 'ply' line)"
                                : "PLY header has no 'end_header' line (file truncated?)");
    }
    std::string_view line = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (n == 1) {
      if (line != "ply") return parse_error("not a PLY file (it does not start with 'ply')");
      continue;
    }
    const auto w = split_words(line);
    if (w.empty()) continue;
    if (w[0] == "comment") {
      const std::size_t body = line.find("comment") + 7;
      auto applied = apply_metadata(line.substr(body), meta, cloud);
      if (!applied) return header_error(n, applied.error().message);
      continue;
    }
    if (w[0] == "obj_info") continue;
    if (w[0] == "end_header") {
      if (!have_format) return header_error(n, "no 'format' line before 'end_header'");
      h.data_offset = pos;
      h.lines = n;
      return h;
    }
    if (w[0] == "format") {
      if (w.size() != 3)
        return header_error(n,
                            "expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      if (w[1] == "ascii") {
        h.format = Format::kAscii;
      } else if (w[1] == "binary_little_endian") {
        h.format = Format::kLittle;
      } else if (w[1] == "binary_big_endian") {
        h.format = Format::kBig;
      } else {
        return header_error(n, "unknown format " + quoted(w[1]));
      }
      have_format = true;
      continue;
    }
    if (w[0] == "element") {
      const auto count = w.size() == 3 ? parse_uint(w[2]) : std::nullopt;
      if (!count) return header_error(n, "expected 'element NAME COUNT'");
      Element e;
      e.name = std::string(w[1]);
      e.kind = e.name == "vertex" ? Kind::kVertex : e.name == "pose" ? Kind::kPose : Kind::kOther;
      if (e.kind != Kind::kOther) {  // (only these are looked for: no quadratic scan)
        for (const auto& other : h.elements) {
          if (other.kind == e.kind) return header_error(n, "a second '" + e.name + "' element");
        }
      }
      e.count = *count;
      h.elements.push_back(std::move(e));
      continue;
    }
    if (w[0] == "property") {
      if (h.elements.empty()) return header_error(n, "'property' before any 'element'");
      Property p;
      if (w.size() == 5 && w[1] == "list") {
        const auto ct = scalar_named(w[2]);
        const auto it = scalar_named(w[3]);
        if (!ct || !it || !scalar_is_integer(*ct))
          return header_error(n, "bad list property types " + quoted(line));
        p.list = true;
        p.count_type = *ct;
        p.type = *it;
        p.name = std::string(w[4]);
      } else if (w.size() == 3) {
        const auto t = scalar_named(w[1]);
        if (!t) return header_error(n, "unknown property type " + quoted(w[1]));
        p.type = *t;
        p.name = std::string(w[2]);
      } else {
        return header_error(
            n, "expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'");
      }
      Element& e = h.elements.back();
      if (!p.list) p.target = target_of(e.kind, p.name);
      e.props.push_back(std::move(p));
      continue;
    }
    return header_error(n, "unknown keyword " + quoted(w[0]));
  }
}

// Checks element counts against the data size so that nothing is allocated from a header
// count that the bytes cannot hold.
Expected<void> check_counts(const Header& h, std::size_t data_bytes) {
  for (const auto& e : h.elements) {
    if (e.count == 0) continue;
    if (e.props.empty()) {
      if (e.kind == Kind::kOther) continue;
      return parse_error("PLY element '" + e.name + "' has " + std::to_string(e.count) +
                         " entries but no properties");
    }
    // Binary: every instance takes min_bytes(); ASCII: one token and a separator per property.
    const std::size_t per = h.format == Format::kAscii ? 2 * e.props.size() : e.min_bytes();
    if (e.count > (data_bytes + 1) / per) {
      return parse_error("PLY element '" + e.name + "' claims " + std::to_string(e.count) +
                         " entries but the file has only " + std::to_string(data_bytes) +
                         " bytes of data (file truncated?)");
    }
  }
  return {};
}

// Reads the values of one element instance into `vals` (targets only); binary or ASCII.
class DataReader {
 public:
  DataReader(const Header& h, std::string_view data)
      : format_(h.format), data_(data), tokens_(data, h.lines + 1) {}

  Expected<void> read_instance(const Element& e, std::uint64_t index, double* vals) {
    for (const auto& p : e.props) {
      if (p.list) {
        double count = 0;
        if (auto r = value(e, index, p, p.count_type, count); !r) return r;
        const std::size_t limit =
            format_ == Format::kAscii ? (remaining() + 1) / 2 : remaining() / scalar_size(p.type);
        if (!(count >= 0) || count > static_cast<double>(limit)) {
          return fail(
              e, index, p,
              "list length " + std::to_string(count) + " does not fit in the rest of the file");
        }
        const auto items = static_cast<std::size_t>(count);
        for (std::size_t i = 0; i < items; ++i) {
          double ignored = 0;
          if (auto r = value(e, index, p, p.type, ignored); !r) return r;
        }
        continue;
      }
      double v = 0;
      if (auto r = value(e, index, p, p.type, v); !r) return r;
      if (p.target >= 0) vals[p.target] = v;
    }
    return {};
  }

 private:
  std::size_t remaining() const {
    return format_ == Format::kAscii ? tokens_.remaining() : data_.size() - pos_;
  }

  tl::unexpected<Error> fail(const Element& e, std::uint64_t index, const Property& p,
                             const std::string& what) const {
    std::string s = "PLY data";
    if (format_ == Format::kAscii) {
      s += " line " + std::to_string(tokens_.line());
    } else {
      s += " at byte " + std::to_string(pos_);
    }
    return parse_error(s + " (" + e.name + " " + std::to_string(index) + ", property " + p.name +
                       "): " + what);
  }

  Expected<void> value(const Element& e, std::uint64_t index, const Property& p, Scalar type,
                       double& out) {
    if (format_ != Format::kAscii) {
      const std::size_t n = scalar_size(type);
      if (data_.size() - pos_ < n) {
        return fail(e, index, p, "the data ends here (file truncated?)");
      }
      out = load_scalar(reinterpret_cast<const unsigned char*>(data_.data() + pos_), type,
                        format_ == Format::kBig);
      pos_ += n;
      return {};
    }
    std::string_view token;
    if (!tokens_.next(token)) return fail(e, index, p, "the data ends here (file truncated?)");
    const auto v = parse_double(token);
    if (!v || (scalar_is_integer(type) && *v != std::trunc(*v))) {
      return fail(
          e, index, p,
          quoted(token) + (scalar_is_integer(type) ? " is not an integer" : " is not a number"));
    }
    out = *v;
    return {};
  }

  Format format_;
  std::string_view data_;
  std::size_t pos_ = 0;
  TokenCursor tokens_;
};

Expected<void> push_vertex(Cloud& cloud, const double* v, std::uint64_t index) {
  return push_point(cloud,
                    {v[kX], v[kY], v[kZ], v[kSx], v[kSy], v[kSz], v[kRange], v[kTheta], v[kPhi],
                     v[kIntensity], v[kTime], v[kLine], v[kBeam]},
                    "PLY vertex " + std::to_string(index));
}

Expected<void> push_pose(Cloud& cloud, const double* v, std::uint64_t index) {
  const auto time = seconds_to_ns(v[kPTime]);
  const auto q = unit_quaternion(v[kQw], v[kQx], v[kQy], v[kQz]);
  if (!time || !q || !std::isfinite(v[kTx]) || !std::isfinite(v[kTy]) || !std::isfinite(v[kTz])) {
    return parse_error("PLY pose " + std::to_string(index) +
                       ": needs a time within 9.2e9 s, a finite translation and a non-zero "
                       "quaternion");
  }
  StampedPose pose;
  pose.time = mono_from_ns(*time);
  pose.translation = {v[kTx], v[kTy], v[kTz]};
  pose.rotation = *q;
  cloud.push_track(pose);
  return {};
}

}  // namespace

std::string encode_ply(const Cloud& cloud, PlyEncoding encoding) {
  std::string out = header(cloud, encoding);
  if (encoding == PlyEncoding::kBinary) {
    out.reserve(out.size() + cloud.size() * 54 + cloud.track.size() * 64);
    append_binary(out, cloud);
  } else {
    out.reserve(out.size() + cloud.size() * 140 + cloud.track.size() * 160);
    append_ascii(out, cloud);
  }
  return out;
}

Expected<Cloud> decode_ply(std::string_view bytes) {
  Cloud cloud;
  auto h = parse_header(bytes, cloud);
  if (!h) return tl::unexpected(h.error());
  const std::string_view data = bytes.substr(h->data_offset);
  if (auto ok = check_counts(*h, data.size()); !ok) return tl::unexpected(ok.error());

  std::uint64_t vertices = 0, poses = 0;
  for (const auto& e : h->elements) {
    if (e.kind == Kind::kVertex) vertices = e.count;
    if (e.kind == Kind::kPose) poses = e.count;
  }
  bool has_vertex = false;
  for (const auto& e : h->elements) has_vertex |= e.kind == Kind::kVertex;
  if (!has_vertex) return parse_error("PLY file has no 'vertex' element");
  cloud.reserve(static_cast<std::size_t>(vertices), static_cast<std::size_t>(poses));

  DataReader reader(*h, data);
  for (const auto& e : h->elements) {
    for (std::uint64_t i = 0; i < e.count; ++i) {
      if (e.props.empty()) break;  // nothing to read (only possible for other elements)
      std::array<double, kVertexFields> vals{};
      if (auto r = reader.read_instance(e, i, vals.data()); !r) return tl::unexpected(r.error());
      if (e.kind == Kind::kVertex) {
        if (auto r = push_vertex(cloud, vals.data(), i); !r) return tl::unexpected(r.error());
      } else if (e.kind == Kind::kPose) {
        if (auto r = push_pose(cloud, vals.data(), i); !r) return tl::unexpected(r.error());
      }
    }
  }
  return cloud;
}

}  // namespace yawscan::core::formats
