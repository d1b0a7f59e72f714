// PCD v0.7 codec (see pcd.hpp; layout in docs/formats.md; the format:
// https://pointclouds.org/documentation/tutorials/pcd_file_format.html).
#include "yawscan/core/formats/pcd.hpp"

#include <array>
#include <cmath>
#include <cstring>

#include "codec_util.hpp"

namespace yawscan::core::formats {

using namespace detail;

namespace {

enum Target { kX, kY, kZ, kIntensity, kRange, kTheta, kPhi, kTime, kLine, kBeam, kSx, kSy, kSz };
constexpr std::size_t kTargets = 13;
constexpr std::array<std::string_view, kTargets> kNames = {
    "x",    "y",    "z",    "intensity", "range",    "theta",   "phi",
    "time", "line", "beam", "sensor_x",  "sensor_y", "sensor_z"};

// ---- The writer.

std::string header(const Cloud& c, PcdEncoding encoding) {
  std::string h = "# .PCD v0.7 - Point Cloud Data file format\n";
  append_metadata(h, "# ", c);
  h += "VERSION 0.7\nFIELDS";
  for (auto n : kNames) h.append(" ").append(n);
  h += "\nSIZE 4 4 4 4 4 4 4 8 4 2 4 4 4\nTYPE F F F F F F F F U U F F F\n";
  h += "COUNT 1 1 1 1 1 1 1 1 1 1 1 1 1\nWIDTH ";
  append_uint(h, c.size());
  h += "\nHEIGHT 1\nVIEWPOINT";
  const auto& o = c.origin;
  for (double v : {o.translation.x(), o.translation.y(), o.translation.z(), o.rotation.w(),
                   o.rotation.x(), o.rotation.y(), o.rotation.z()}) {
    h += ' ';
    append_double(h, v);
  }
  h += "\nPOINTS ";
  append_uint(h, c.size());
  h += encoding == PcdEncoding::kBinary ? "\nDATA binary\n" : "\nDATA ascii\n";
  return h;
}

// ---- The reader.

struct Field {
  std::string name;
  std::size_t size = 4;
  char type = 'F';
  std::size_t count = 1;
  Scalar scalar = Scalar::kF32;
  int target = -1;
  bool padding() const { return name == "_"; }
};

enum class Data { kAscii, kBinary, kCompressed };

struct Header {
  std::vector<Field> fields;
  std::uint64_t points = 0;
  Data data = Data::kAscii;
  std::size_t data_offset = 0;
  std::size_t lines = 0;
};

tl::unexpected<Error> header_error(std::size_t line, const std::string& what) {
  return parse_error("PCD header line " + std::to_string(line) + ": " + what);
}

std::optional<Scalar> scalar_for(char type, std::size_t size) {
  switch (type) {
    case 'F':
      return size == 4   ? std::optional(Scalar::kF32)
             : size == 8 ? std::optional(Scalar::kF64)
                         : std::nullopt;
    case 'I':
      return size == 1   ? std::optional(Scalar::kI8)
             : size == 2 ? std::optional(Scalar::kI16)
             : size == 4 ? std::optional(Scalar::kI32)
             : size == 8 ? std::optional(Scalar::kI64)
                         : std::nullopt;
    case 'U':
      return size == 1   ? std::optional(Scalar::kU8)
             : size == 2 ? std::optional(Scalar::kU16)
             : size == 4 ? std::optional(Scalar::kU32)
             : size == 8 ? std::optional(Scalar::kU64)
                         : std::nullopt;
    default:
      return std::nullopt;
  }
}

Expected<Header> parse_header(std::string_view bytes, Cloud& cloud) {
  Header h;
  MetadataState meta;
  bool have_fields = false, have_size = false, have_type = false;
  std::optional<std::uint64_t> width, height, points;
  std::optional<std::array<double, 7>> viewpoint;
  std::size_t pos = 0;
  bool any_keyword = false;
  for (std::size_t n = 1;; ++n) {
    const std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) {
      return parse_error(any_keyword ? "PCD header has no 'DATA' line (file truncated?)"
                                     : "not a PCD file (no header)");
    }
    std::string_view line = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    if (!line.empty() && line[0] == '#') {
      auto applied = apply_metadata(line.substr(1), meta, cloud);
      if (!applied) return header_error(n, applied.error().message);
      continue;
    }
    const auto w = split_words(line);
    if (w.empty()) continue;
    const std::string_view key = w[0];
    const std::size_t nv = w.size() - 1;
    auto numbers = [&](std::vector<std::uint64_t>& out) {
      out.clear();
      for (std::size_t i = 1; i < w.size(); ++i) {
        const auto v = parse_uint(w[i]);
        if (!v) return false;
        out.push_back(*v);
      }
      return true;
    };
    std::vector<std::uint64_t> u;
    if (key == "VERSION") {
      any_keyword = true;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      if (nv == 0) return header_error(n, "FIELDS lists no field");
      h.fields.clear();
      for (std::size_t i = 1; i < w.size(); ++i) {
        Field f;
        f.name = std::string(w[i]);
        for (std::size_t t = 0; t < kTargets; ++t)
          if (kNames[t] == f.name) f.target = static_cast<int>(t);
        h.fields.push_back(std::move(f));
      }
      have_fields = any_keyword = true;
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      if (!have_fields) return header_error(n, std::string(key) + " before FIELDS");
      if (nv != h.fields.size()) {
        return header_error(n, std::string(key) + " has " + std::to_string(nv) + " entries for " +
                                   std::to_string(h.fields.size()) + " fields");
      }
      if (key == "TYPE") {
        for (std::size_t i = 0; i < nv; ++i) {
          if (w[i + 1].size() != 1)
            return header_error(n, "TYPE " + quoted(w[i + 1]) + " is not F, I or U");
          h.fields[i].type = w[i + 1][0];
        }
        have_type = true;
      } else {
        if (!numbers(u)) return header_error(n, std::string(key) + " needs whole numbers");
        for (std::size_t i = 0; i < nv; ++i) {
          if (u[i] == 0 || u[i] > (key == "SIZE" ? 8u : 1u << 20)) {
            return header_error(n, std::string(key) + " " + std::to_string(u[i]) + " of field '" +
                                       h.fields[i].name + "' is out of range");
          }
          (key == "SIZE" ? h.fields[i].size : h.fields[i].count) = static_cast<std::size_t>(u[i]);
        }
        have_size |= key == "SIZE";
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (nv != 1 || !numbers(u))
        return header_error(n, std::string(key) + " needs one whole number");
      (key == "WIDTH" ? width : key == "HEIGHT" ? height : points) = u[0];
      any_keyword = true;
    } else if (key == "VIEWPOINT") {
      std::array<double, 7> v{};
      bool ok = nv == 7;
      for (std::size_t i = 0; ok && i < 7; ++i) {
        const auto d = parse_double(w[i + 1]);
        ok = d && std::isfinite(*d);
        if (ok) v[i] = *d;
      }
      if (!ok) return header_error(n, "VIEWPOINT needs 7 numbers: tx ty tz qw qx qy qz");
      viewpoint = v;
      any_keyword = true;
    } else if (key == "DATA") {
      if (nv != 1) return header_error(n, "expected 'DATA ascii|binary|binary_compressed'");
      if (w[1] == "ascii") {
        h.data = Data::kAscii;
      } else if (w[1] == "binary") {
        h.data = Data::kBinary;
      } else if (w[1] == "binary_compressed") {
        h.data = Data::kCompressed;
      } else {
        return header_error(n, "unknown DATA " + quoted(w[1]));
      }
      h.data_offset = pos;
      h.lines = n;
      break;
    } else {
      return any_keyword ? header_error(n, "unknown keyword " + quoted(key))
                         : parse_error("not a PCD file (it starts with " + quoted(line) + ")");
    }
  }
  if (!have_fields) return header_error(h.lines, "no FIELDS line before DATA");
  for (auto& f : h.fields) {
    if (!have_size) f.size = 4;
    if (!have_type) f.type = 'F';
    const auto s = scalar_for(f.type, f.size);
    if (!s) {
      return parse_error("PCD field '" + f.name + "': TYPE " + std::string(1, f.type) +
                         " with SIZE " + std::to_string(f.size) + " is not a PCD type");
    }
    f.scalar = *s;
  }
  if (!points && !width) return header_error(h.lines, "neither WIDTH nor POINTS given");
  if (!width) width = *points, height = 1;
  if (!height) height = 1;
  if (*height != 0 && *width > UINT64_MAX / *height)
    return parse_error("PCD WIDTH x HEIGHT overflows");
  const std::uint64_t wh = *width * *height;
  if (points && *points != wh) {
    return parse_error("PCD POINTS " + std::to_string(*points) +
                       " is not WIDTH x HEIGHT = " + std::to_string(wh));
  }
  h.points = wh;
  if (viewpoint) {
    const auto& v = *viewpoint;
    const auto q = unit_quaternion(v[3], v[4], v[5], v[6]);
    if (!q) return parse_error("PCD VIEWPOINT has a zero quaternion");
    cloud.origin.translation = {v[0], v[1], v[2]};
    cloud.origin.rotation = *q;
  }
  return h;
}

// LZF (liblzf, as PCL uses it): false on any inconsistency.
bool lzf_decompress(std::string_view in, std::string& out) {
  std::size_t ip = 0, op = 0;
  const std::size_t out_len = out.size();
  while (ip < in.size()) {
    const unsigned ctrl = static_cast<unsigned char>(in[ip++]);
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1u;
      if (len > in.size() - ip || len > out_len - op) return false;
      std::memcpy(out.data() + op, in.data() + ip, len);
      ip += len;
      op += len;
      continue;
    }
    std::size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip >= in.size()) return false;
      len += static_cast<unsigned char>(in[ip++]);
    }
    if (ip >= in.size()) return false;
    const std::size_t back = ((ctrl & 0x1Fu) << 8) + static_cast<unsigned char>(in[ip++]) + 1;
    len += 2;
    if (back > op || len > out_len - op) return false;
    for (std::size_t k = 0; k < len; ++k) out[op + k] = out[op - back + k];
    op += len;
  }
  return op == out_len;
}

Expected<void> push_one(Cloud& cloud, const double* v, std::uint64_t index) {
  return push_point(cloud,
                    {v[kX], v[kY], v[kZ], v[kSx], v[kSy], v[kSz], v[kRange], v[kTheta], v[kPhi],
                     v[kIntensity], v[kTime], v[kLine], v[kBeam]},
                    "PCD point " + std::to_string(index));
}

Expected<void> read_binary(const Header& h, std::string_view data, Cloud& cloud) {
  std::size_t record = 0;
  for (const auto& f : h.fields) record += f.size * f.count;
  if (h.points > data.size() / record) {
    return parse_error("PCD DATA binary: " + std::to_string(h.points) + " points of " +
                       std::to_string(record) + " bytes need more than the " +
                       std::to_string(data.size()) + " bytes there (file truncated?)");
  }
  cloud.reserve(static_cast<std::size_t>(h.points), 0);
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  for (std::uint64_t i = 0; i < h.points; ++i) {
    std::array<double, kTargets> v{};
    for (const auto& f : h.fields) {
      if (f.target >= 0) v[static_cast<std::size_t>(f.target)] = load_scalar(p, f.scalar, false);
      p += f.size * f.count;
    }
    if (auto r = push_one(cloud, v.data(), i); !r) return r;
  }
  return {};
}

Expected<void> read_compressed(const Header& h, std::string_view data, Cloud& cloud) {
  if (data.size() < 8)
    return parse_error("PCD DATA binary_compressed: no size words (file truncated?)");
  const auto* b = reinterpret_cast<const unsigned char*>(data.data());
  const auto compressed = static_cast<std::size_t>(load_scalar(b, Scalar::kU32, false));
  const auto uncompressed = static_cast<std::size_t>(load_scalar(b + 4, Scalar::kU32, false));
  if (compressed > data.size() - 8) {
    return parse_error("PCD DATA binary_compressed: " + std::to_string(compressed) +
                       " compressed bytes announced, " + std::to_string(data.size() - 8) +
                       " there (file truncated?)");
  }
  std::size_t record = 0;  // padding fields ('_') are not stored compressed
  for (const auto& f : h.fields)
    if (!f.padding()) record += f.size * f.count;
  if (h.points != 0 &&
      (record == 0 || h.points > uncompressed / record || h.points * record != uncompressed)) {
    return parse_error("PCD DATA binary_compressed: " + std::to_string(uncompressed) +
                       " uncompressed bytes do not hold " + std::to_string(h.points) +
                       " points of " + std::to_string(record) + " bytes");
  }
  // LZF expands at most 88-fold (3 bytes for a 264-byte back-reference).
  if (uncompressed / 100 > compressed) {
    return parse_error("PCD DATA binary_compressed: " + std::to_string(compressed) +
                       " bytes cannot expand to " + std::to_string(uncompressed));
  }
  std::string raw(uncompressed, '\0');
  if (!lzf_decompress(data.substr(8, compressed), raw)) {
    return parse_error("PCD DATA binary_compressed: the LZF data is corrupt");
  }
  // Field-major: all points' values of the first field, then the second, ...
  std::vector<std::size_t> column;
  std::size_t offset = 0;
  for (const auto& f : h.fields) {
    column.push_back(offset);
    if (!f.padding()) offset += f.size * f.count * static_cast<std::size_t>(h.points);
  }
  cloud.reserve(static_cast<std::size_t>(h.points), 0);
  const auto* r = reinterpret_cast<const unsigned char*>(raw.data());
  for (std::uint64_t i = 0; i < h.points; ++i) {
    std::array<double, kTargets> v{};
    for (std::size_t k = 0; k < h.fields.size(); ++k) {
      const auto& f = h.fields[k];
      if (f.padding() || f.target < 0) continue;
      v[static_cast<std::size_t>(f.target)] =
          load_scalar(r + column[k] + i * f.size * f.count, f.scalar, false);
    }
    if (auto ok = push_one(cloud, v.data(), i); !ok) return ok;
  }
  return {};
}

Expected<void> read_ascii(const Header& h, std::string_view data, Cloud& cloud) {
  std::size_t values = 0;
  for (const auto& f : h.fields) values += f.count;
  if (h.points > (data.size() + 1) / (2 * values)) {
    return parse_error("PCD DATA ascii: " + std::to_string(h.points) +
                       " points cannot fit in the " + std::to_string(data.size()) +
                       " bytes there (file truncated?)");
  }
  cloud.reserve(static_cast<std::size_t>(h.points), 0);
  TokenCursor tokens(data, h.lines + 1);
  for (std::uint64_t i = 0; i < h.points; ++i) {
    std::array<double, kTargets> v{};
    for (const auto& f : h.fields) {
      for (std::size_t c = 0; c < f.count; ++c) {
        std::string_view token;
        if (!tokens.next(token)) {
          return parse_error("PCD data line " + std::to_string(tokens.line()) + ": point " +
                             std::to_string(i) + " of " + std::to_string(h.points) +
                             " is cut off (file truncated?)");
        }
        const auto d = parse_double(token);
        if (!d || (scalar_is_integer(f.scalar) && *d != std::trunc(*d))) {
          return parse_error("PCD data line " + std::to_string(tokens.line()) + " (field '" +
                             f.name + "'): " + quoted(token) + " is not a number of type " +
                             std::string(1, f.type));
        }
        if (c == 0 && f.target >= 0) v[static_cast<std::size_t>(f.target)] = *d;
      }
    }
    if (auto r = push_one(cloud, v.data(), i); !r) return r;
  }
  return {};
}

}  // namespace

std::string encode_pcd(const Cloud& c, PcdEncoding encoding) {
  std::string out = header(c, encoding);
  if (encoding == PcdEncoding::kBinary) {
    out.reserve(out.size() + c.size() * 54);
    for (std::size_t i = 0; i < c.size(); ++i) {
      for (float v :
           {c.x[i], c.y[i], c.z[i], c.intensity[i], c.range_m[i], c.theta_rad[i], c.phi_rad[i]}) {
        put_le(out, v);
      }
      put_le(out, ns_to_seconds(c.time_ns[i]));
      put_le(out, c.line[i]);
      put_le(out, c.beam[i]);
      for (float v : {c.sx[i], c.sy[i], c.sz[i]}) put_le(out, v);
    }
    return out;
  }
  out.reserve(out.size() + c.size() * 140);
  for (std::size_t i = 0; i < c.size(); ++i) {
    for (float v :
         {c.x[i], c.y[i], c.z[i], c.intensity[i], c.range_m[i], c.theta_rad[i], c.phi_rad[i]}) {
      append_float(out, v);
      out += ' ';
    }
    append_seconds(out, c.time_ns[i]);
    out += ' ';
    append_uint(out, c.line[i]);
    out += ' ';
    append_uint(out, c.beam[i]);
    for (float v : {c.sx[i], c.sy[i], c.sz[i]}) {
      out += ' ';
      append_float(out, v);
    }
    out += '\n';
  }
  return out;
}

Expected<Cloud> decode_pcd(std::string_view bytes) {
  Cloud cloud;
  auto h = parse_header(bytes, cloud);
  if (!h) return tl::unexpected(h.error());
  const std::string_view data = bytes.substr(h->data_offset);
  Expected<void> ok;
  switch (h->data) {
    case Data::kAscii:
      ok = read_ascii(*h, data, cloud);
      break;
    case Data::kBinary:
      ok = read_binary(*h, data, cloud);
      break;
    case Data::kCompressed:
      ok = read_compressed(*h, data, cloud);
      break;
  }
  if (!ok) return tl::unexpected(ok.error());
  return cloud;
}

}  // namespace yawscan::core::formats
