// Cloud files on disk: read a .ply, .pcd, .csv or .3d (+ .pose) file by its extension, and write a
// cloud in any format atomically. Thin: the codecs are core/formats/ (pure); the I/O is
// file_io.hpp's whole-file read and atomic replace.
#pragma once

#include <string>
#include <vector>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/error.hpp"
#include "yawscan/core/formats/cloud_format.hpp"

namespace yawscan::drivers {

// Picks the reader by the extension (.ply, .pcd, .csv, .3d; any case). A .3d file needs the .pose
// beside it; its scan number comes from the name ("scan007.3d" -> index 7). Errors name the
// file: "<path>: <what and where>".
core::Expected<core::Cloud> read_cloud(const std::string& path);

// Writes `cloud` as dir/stem.ply, dir/stem.pcd, dir/stem.csv, or dir/stem.3d and dir/stem.pose
// (3DTK wants stems like "scan007"), each file atomically. Returns the paths written.
core::Expected<std::vector<std::string>> write_cloud(const core::Cloud& cloud,
                                                     core::formats::CloudFormat format,
                                                     const std::string& dir,
                                                     const std::string& stem);

}  // namespace yawscan::drivers
