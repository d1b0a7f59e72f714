// The point-cloud file formats by name ("ply", "pcd", "3dtk", "csv", ...) for the configuration and
// the CLI, and one entry point that encodes a cloud in any of them. Layouts: docs/formats.md.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/error.hpp"

namespace yawscan::core::formats {

enum class CloudFormat {
  kPly,              // binary little-endian PLY with every field and the track
  kPlyAscii,         // the same as text
  kPcd,              // PCD v0.7, DATA binary
  kPcdAscii,         // PCD v0.7, DATA ascii
  k3dtk,             // 3DTK "uos": scanNNN.3d (x y z, cm) + scanNNN.pose
  k3dtkReflectance,  // 3DTK "uosr": x y z reflectance
  kCsv,              // comma-separated text with a header line naming the columns
};

inline constexpr std::array<CloudFormat, 7> kCloudFormats = {
    CloudFormat::kPly,  CloudFormat::kPlyAscii,        CloudFormat::kPcd, CloudFormat::kPcdAscii,
    CloudFormat::k3dtk, CloudFormat::k3dtkReflectance, CloudFormat::kCsv};

// "ply", "ply_ascii", "pcd", "pcd_ascii", "3dtk", "3dtk_reflectance", "csv".
std::string_view to_string(CloudFormat format);
// The names above; anything else is kInvalidArgument naming the valid ones.
Expected<CloudFormat> parse_cloud_format(std::string_view name);
// "ply, ply_ascii, pcd, pcd_ascii, 3dtk, 3dtk_reflectance, csv" for help texts and messages.
std::string cloud_format_names();

// One file of an encoded cloud: the extension to append to the stem (".ply", ".3d", ...) and
// its bytes.
struct EncodedFile {
  std::string extension;
  std::string bytes;
};

// The files of `cloud` in `format`: one for PLY, PCD and CSV, two (.3d, .pose) for 3DTK.
std::vector<EncodedFile> encode_cloud(const Cloud& cloud, CloudFormat format);

}  // namespace yawscan::core::formats
