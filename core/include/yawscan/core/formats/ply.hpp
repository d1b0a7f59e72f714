// PLY (Stanford polygon format) for clouds: the yawscan layout (every point field, the origin,
// the mount and the pose track; docs/formats.md) as binary_little_endian or ascii, and a reader
// that also takes other programs' PLY files (any scalar types, either byte order, extra
// elements and list properties skipped). Pure: bytes in, bytes out.
#pragma once

#include <string>
#include <string_view>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/error.hpp"

namespace yawscan::core::formats {

enum class PlyEncoding { kBinary, kAscii };

std::string encode_ply(const Cloud& cloud, PlyEncoding encoding);

// Any bytes: a cloud, or kParse naming what is wrong and where (header line, byte offset or
// data line). Vertex properties it does not know are ignored; missing ones read as 0.
Expected<Cloud> decode_ply(std::string_view bytes);

}  // namespace yawscan::core::formats
