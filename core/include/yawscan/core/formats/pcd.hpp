// PCD v0.7 (the Point Cloud Library's format) for clouds: FIELDS x y z intensity range theta phi
// time line beam sensor_x sensor_y sensor_z, VIEWPOINT = the origin pose, DATA binary or ascii
// (docs/formats.md). The reader also takes other programs' files (any fields, COUNT > 1,
// organised clouds, DATA binary_compressed). The track is not stored. Pure.
#pragma once

#include <string>
#include <string_view>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/error.hpp"

namespace yawscan::core::formats {

enum class PcdEncoding { kBinary, kAscii };

std::string encode_pcd(const Cloud& cloud, PcdEncoding encoding);

// Any bytes: a cloud, or kParse naming what is wrong and where. Unknown fields are ignored;
// missing ones read as 0.
Expected<Cloud> decode_pcd(std::string_view bytes);

}  // namespace yawscan::core::formats
