// Cloud format names and the one encoding entry point (see cloud_format.hpp).
#include "yawscan/core/formats/cloud_format.hpp"

#include "yawscan/core/formats/csv.hpp"
#include "yawscan/core/formats/pcd.hpp"
#include "yawscan/core/formats/ply.hpp"
#include "yawscan/core/formats/three_dtk.hpp"

namespace yawscan::core::formats {

std::string_view to_string(CloudFormat format) {
  switch (format) {
    case CloudFormat::kPly:
      return "ply";
    case CloudFormat::kPlyAscii:
      return "ply_ascii";
    case CloudFormat::kPcd:
      return "pcd";
    case CloudFormat::kPcdAscii:
      return "pcd_ascii";
    case CloudFormat::k3dtk:
      return "3dtk";
    case CloudFormat::k3dtkReflectance:
      return "3dtk_reflectance";
    case CloudFormat::kCsv:
      return "csv";
  }
  return "unknown";
}

std::string cloud_format_names() {
  std::string names;
  for (auto f : kCloudFormats) {
    if (!names.empty()) names += ", ";
    names += to_string(f);
  }
  return names;
}

Expected<CloudFormat> parse_cloud_format(std::string_view name) {
  for (auto f : kCloudFormats)
    if (to_string(f) == name) return f;
  return make_error(ErrorCode::kInvalidArgument, "cloud format '" + std::string(name) +
                                                     "' is not one of " + cloud_format_names());
}

std::vector<EncodedFile> encode_cloud(const Cloud& cloud, CloudFormat format) {
  switch (format) {
    case CloudFormat::kPly:
    case CloudFormat::kPlyAscii:
      return {{".ply", encode_ply(cloud, format == CloudFormat::kPly ? PlyEncoding::kBinary
                                                                     : PlyEncoding::kAscii)}};
    case CloudFormat::kPcd:
    case CloudFormat::kPcdAscii:
      return {{".pcd", encode_pcd(cloud, format == CloudFormat::kPcd ? PcdEncoding::kBinary
                                                                     : PcdEncoding::kAscii)}};
    case CloudFormat::k3dtk:
    case CloudFormat::k3dtkReflectance: {
      auto scan = encode_3dtk(cloud, format == CloudFormat::k3dtkReflectance);
      return {{".3d", std::move(scan.points)}, {".pose", std::move(scan.pose)}};
    }
    case CloudFormat::kCsv:
      return {{".csv", encode_csv(cloud)}};
  }
  return {};
}

}  // namespace yawscan::core::formats
