// CSV codec (see csv.hpp; layout in docs/formats.md).
#include "yawscan/core/formats/csv.hpp"

#include <array>
#include <charconv>
#include <optional>

#include "codec_util.hpp"

namespace yawscan::core::formats {

using namespace detail;

namespace {

enum Column { kX, kY, kZ, kIntensity, kRange, kTheta, kPhi, kTime, kLine, kBeam, kSx, kSy, kSz };
constexpr std::size_t kColumns = 13;
constexpr std::array<std::string_view, kColumns> kNames = {
    "x",       "y",    "z",    "intensity", "range_m", "theta_rad", "phi_rad",
    "time_ns", "line", "beam", "sx",        "sy",      "sz"};
// |time| <= 9.2e9 s, as in the other formats, so that every writer's reader takes it back.
constexpr std::int64_t kMaxTimeNs = 9'200'000'000'000'000'000;

// Shortest text that reads back bit-identical ("0.1", "1e-05", "nan").
void append_shortest(std::string& out, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> fields;
  for (;;) {
    const std::size_t comma = line.find(',');
    fields.push_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) return fields;
    line.remove_prefix(comma + 1);
  }
}

template <class T>
std::optional<T> parse_number(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-') s.remove_prefix(1);
  T v{};
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc{} || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

// Straight to float (bit-identical for what the writer wrote); beyond its range through a double
// (to +-inf) as the other readers do.
std::optional<float> parse_float(std::string_view s) {
  if (const auto f = parse_number<float>(s)) return f;
  const auto d = parse_double(s);
  if (!d) return std::nullopt;
  return to_float(*d);
}

std::string lower(std::string_view s) {
  std::string l(s);
  for (char& c : l)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return l;
}

tl::unexpected<Error> line_error(std::size_t line, const std::string& what) {
  return parse_error("CSV line " + std::to_string(line) + ": " + what);
}

// The header's columns: each file column's target (-1: ignored).
Expected<std::vector<int>> parse_header(std::string_view line, std::size_t n) {
  if (line.substr(0, 2) == "//") line.remove_prefix(2);  // CloudCompare's header mark
  std::vector<int> targets;
  std::array<bool, kColumns> seen{};
  for (const std::string_view field : split_commas(line)) {
    const std::string name = lower(field);
    int target = -1;
    for (std::size_t t = 0; t < kColumns; ++t) {
      if (kNames[t] == name) target = static_cast<int>(t);
    }
    if (target >= 0) {
      if (seen[static_cast<std::size_t>(target)])
        return line_error(n, "column '" + name + "' appears twice");
      seen[static_cast<std::size_t>(target)] = true;
    }
    targets.push_back(target);
  }
  if (!seen[kX] || !seen[kY] || !seen[kZ]) {
    return line_error(n, "expected the header line naming the columns, with x, y and z (" +
                             std::string(kCsvHeader) + "), not " + quoted(line));
  }
  return targets;
}

Expected<void> parse_row(const std::vector<std::string_view>& fields,
                         const std::vector<int>& targets, std::size_t n, Cloud& cloud) {
  if (fields.size() != targets.size()) {
    return line_error(n, std::to_string(fields.size()) + " fields for the header's " +
                             std::to_string(targets.size()) + " columns");
  }
  std::array<float, kColumns> f{};
  std::int64_t time = 0;
  std::uint32_t line = 0;
  std::uint16_t beam = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const int t = targets[i];
    if (t < 0) continue;
    bool ok = true;
    const char* type = "a number";
    if (t == kTime) {
      const auto v = parse_number<std::int64_t>(fields[i]);
      ok = v && *v >= -kMaxTimeNs && *v <= kMaxTimeNs;
      type = "an integer of nanoseconds within 9.2e18";
      if (ok) time = *v;
    } else if (t == kLine) {
      const auto v = parse_number<std::uint32_t>(fields[i]);
      ok = v.has_value();
      type = "an integer 0..4294967295";
      if (ok) line = *v;
    } else if (t == kBeam) {
      const auto v = parse_number<std::uint16_t>(fields[i]);
      ok = v.has_value();
      type = "an integer 0..65535";
      if (ok) beam = *v;
    } else {
      const auto v = parse_float(fields[i]);
      ok = v.has_value();
      if (ok) f[static_cast<std::size_t>(t)] = *v;
    }
    if (!ok) {
      return line_error(n, "column '" + std::string(kNames[static_cast<std::size_t>(t)]) +
                               "': " + quoted(fields[i]) + " is not " + type);
    }
  }
  CloudPoint p;
  p.world = {f[kX], f[kY], f[kZ]};
  p.sensor = {f[kSx], f[kSy], f[kSz]};
  p.range_m = f[kRange];
  p.theta_rad = f[kTheta];
  p.phi_rad = f[kPhi];
  p.intensity = f[kIntensity];
  p.time = mono_from_ns(time);
  p.line = line;
  p.beam = beam;
  cloud.push(p);
  return {};
}

}  // namespace

std::string encode_csv(const Cloud& c) {
  std::string out;
  append_metadata(out, "# ", c);
  out.append(kCsvHeader) += '\n';
  out.reserve(out.size() + c.size() * 120);
  for (std::size_t i = 0; i < c.size(); ++i) {
    for (float v :
         {c.x[i], c.y[i], c.z[i], c.intensity[i], c.range_m[i], c.theta_rad[i], c.phi_rad[i]}) {
      append_shortest(out, v);
      out += ',';
    }
    out += std::to_string(c.time_ns[i]);
    out += ',';
    append_uint(out, c.line[i]);
    out += ',';
    append_uint(out, c.beam[i]);
    for (float v : {c.sx[i], c.sy[i], c.sz[i]}) {
      out += ',';
      append_shortest(out, v);
    }
    out += '\n';
  }
  return out;
}

Expected<Cloud> decode_csv(std::string_view text) {
  Cloud cloud;
  MetadataState meta;
  std::optional<std::vector<int>> targets;
  std::size_t pos = 0;
  for (std::size_t n = 1; pos < text.size(); ++n) {
    const std::size_t eol = text.find('\n', pos);
    const std::string_view line =
        text.substr(pos, eol == std::string_view::npos ? std::string_view::npos : eol - pos);
    pos = eol == std::string_view::npos ? text.size() : eol + 1;
    if (trim(line).empty()) continue;
    if (!targets) {
      if (line[0] == '#') {
        auto applied = apply_metadata(line.substr(1), meta, cloud);
        if (!applied) return line_error(n, applied.error().message);
        continue;
      }
      auto header = parse_header(trim(line), n);
      if (!header) return tl::unexpected(header.error());
      targets = std::move(*header);
      continue;
    }
    if (auto ok = parse_row(split_commas(line), *targets, n, cloud); !ok) {
      return tl::unexpected(ok.error());
    }
  }
  if (!targets) return parse_error("CSV has no header line (x,y,z,...): not a cloud file");
  return cloud;
}

}  // namespace yawscan::core::formats
