// CSV for clouds (spreadsheets, pandas, CloudCompare's ASCII import): '#' metadata lines (scan,
// origin, mount; docs/formats.md), a header line naming the columns, then one point per line,
// comma-separated. The reader takes the columns in any order by name (unknown ones ignored,
// missing ones 0; x, y and z required) and refuses malformed rows naming the line. Pure.
#pragma once

#include <string>
#include <string_view>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/error.hpp"

namespace yawscan::core::formats {

// "x,y,z,intensity,range_m,theta_rad,phi_rad,time_ns,line,beam,sx,sy,sz"
inline constexpr std::string_view kCsvHeader =
    "x,y,z,intensity,range_m,theta_rad,phi_rad,time_ns,line,beam,sx,sy,sz";

std::string encode_csv(const Cloud& cloud);

// Any bytes: a cloud, or kParse naming what is wrong and the line. The track is not stored.
Expected<Cloud> decode_csv(std::string_view text);

}  // namespace yawscan::core::formats
