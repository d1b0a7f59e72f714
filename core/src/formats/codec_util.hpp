// Pieces the cloud codecs share (internal): locale-free number text, exact seconds, scalar
// types in bytes, bounded cursors over untrusted input, and the yawscan metadata lines that PLY
// "comment" lines and PCD "#" lines carry.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/error.hpp"

namespace yawscan::core::formats::detail {

tl::unexpected<Error> parse_error(std::string message);
// Untrusted text for a message: in quotes, at most 80 characters, control bytes as '?'.
std::string quoted(std::string_view s);

// ---- Numbers as text (never the C locale's decimal comma).
void append_float(std::string& out, float v);  // like %.9g: reads back bit-identical
void append_double(std::string& out, double v, int precision = 17);  // like %.17g
void append_uint(std::string& out, std::uint64_t v);
void append_seconds(std::string& out, std::int64_t ns);  // exact, 9 decimals: "-1.000000002"

// Whole-token parses; nullopt on anything else. Doubles take nan and inf.
std::optional<double> parse_double(std::string_view s);
std::optional<std::uint64_t> parse_uint(std::string_view s);
// Decimal seconds to ns: exact for up to 9 decimals, else rounded through a double.
std::optional<std::int64_t> parse_seconds(std::string_view s);

// Times in files are limited to |t| <= 9.2e9 s (291 years) so that ns fit an int64 with room.
inline constexpr double kMaxSeconds = 9.2e9;
double ns_to_seconds(std::int64_t ns);  // ns / 1e9, correctly rounded
std::optional<std::int64_t> seconds_to_ns(
    double s);                                  // nearest ns; nullopt if not finite or too big
float to_float(double v);                       // out-of-range values become +-inf
std::optional<std::uint32_t> to_u32(double v);  // integral and in range, else nullopt
std::optional<std::uint16_t> to_u16(double v);

// One point as a reader decoded it (SI units, time in CLOCK_MONOTONIC seconds), appended to the
// cloud after checking time, line and beam; `what` names it in the error ("PLY vertex 12").
struct PointFields {
  double x, y, z, sx, sy, sz, range, theta, phi, intensity, time_s, line, beam;
};
Expected<void> push_point(Cloud& cloud, const PointFields& f, const std::string& what);

// ---- Scalars in bytes.
enum class Scalar { kI8, kU8, kI16, kU16, kI32, kU32, kI64, kU64, kF32, kF64 };
std::size_t scalar_size(Scalar s);
bool scalar_is_integer(Scalar s);
// `p` holds scalar_size(s) bytes in the given byte order; integers are exact up to 2^53.
double load_scalar(const unsigned char* p, Scalar s, bool big_endian);

template <class T>
void put_le(std::string& out, T v);  // float, double, std::uint16_t, std::uint32_t

// ---- Text scanning with line numbers (1-based), "\n" or "\r\n".
std::vector<std::string_view> split_words(std::string_view line);  // on spaces and tabs

// Whitespace-separated tokens over `text`, counting lines for messages.
class TokenCursor {
 public:
  explicit TokenCursor(std::string_view text, std::size_t first_line = 1)
      : text_(text), line_(first_line) {}
  // The next token, or false at the end.
  bool next(std::string_view& token);
  std::size_t line() const { return line_; }  // of the last token returned
  std::size_t remaining() const { return text_.size() - pos_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_;
};

// ---- Rotations read from files: finite, non-zero; normalised unless already unit (so a
// written unit quaternion reads back bit-identical).
std::optional<Eigen::Quaterniond> unit_quaternion(double w, double x, double y, double z);

// ---- The yawscan metadata lines (docs/formats.md), each prefixed with `prefix` ("comment "
// for PLY, "# " for PCD) and ended with '\n'.
void append_metadata(std::string& out, std::string_view prefix, const Cloud& cloud);

// Interprets one metadata line's body (the text after the prefix). Lines before the
// "yawscan cloud 1" marker, and other text, are left alone (false); a malformed yawscan line is
// an error.
struct MetadataState {
  bool marker = false;
};
Expected<bool> apply_metadata(std::string_view body, MetadataState& state, Cloud& cloud);

}  // namespace yawscan::core::formats::detail
