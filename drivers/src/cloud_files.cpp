// Cloud files on disk (see header).
#include "yawscan/drivers/cloud_files.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "yawscan/core/formats/csv.hpp"
#include "yawscan/core/formats/pcd.hpp"
#include "yawscan/core/formats/ply.hpp"
#include "yawscan/core/formats/three_dtk.hpp"
#include "yawscan/drivers/file_io.hpp"

namespace yawscan::drivers {

namespace fs = std::filesystem;
using core::ErrorCode;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

core::Expected<core::Cloud> with_path(core::Expected<core::Cloud> r, const std::string& path) {
  if (!r) return core::make_error(r.error().code, path + ": " + r.error().message);
  return r;
}

// "scan007" -> 7; other names -> 0.
std::uint64_t scan_number(const std::string& stem) {
  if (stem.size() <= 4 || stem.compare(0, 4, "scan") != 0) return 0;
  std::uint64_t n = 0;
  for (std::size_t i = 4; i < stem.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(stem[i])) || i > 22) return 0;
    n = n * 10 + static_cast<std::uint64_t>(stem[i] - '0');
  }
  return n;
}

}  // namespace

core::Expected<core::Cloud> read_cloud(const std::string& path) {
  const fs::path p(path);
  const std::string ext = lower(p.extension().string());
  if (ext != ".ply" && ext != ".pcd" && ext != ".csv" && ext != ".3d") {
    return core::make_error(
        ErrorCode::kInvalidArgument,
        path + ": unknown cloud file extension (expected .ply, .pcd, .csv or .3d)");
  }
  auto bytes = read_file(path);
  if (!bytes) return tl::unexpected(bytes.error());
  if (ext == ".ply") return with_path(core::formats::decode_ply(*bytes), path);
  if (ext == ".pcd") return with_path(core::formats::decode_pcd(*bytes), path);
  if (ext == ".csv") return with_path(core::formats::decode_csv(*bytes), path);

  fs::path pose_path = p;
  pose_path.replace_extension(".pose");
  auto pose = read_file(pose_path.string());
  if (!pose) {
    return core::make_error(pose.error().code,
                            pose.error().message + " (a 3DTK .3d file needs its .pose beside it)");
  }
  auto cloud = with_path(core::formats::decode_3dtk(*bytes, *pose),
                         path + " with " + pose_path.filename().string());
  if (cloud) cloud->index = scan_number(p.stem().string());
  return cloud;
}

core::Expected<std::vector<std::string>> write_cloud(const core::Cloud& cloud,
                                                     core::formats::CloudFormat format,
                                                     const std::string& dir,
                                                     const std::string& stem) {
  if (stem.empty() || stem.find('/') != std::string::npos) {
    return core::make_error(ErrorCode::kInvalidArgument,
                            "cloud file stem '" + stem + "' must be a non-empty file name");
  }
  std::vector<std::string> written;
  for (const auto& file : core::formats::encode_cloud(cloud, format)) {
    const std::string path = (fs::path(dir) / (stem + file.extension)).string();
    if (auto ok = write_file_atomic(path, file.bytes); !ok) return tl::unexpected(ok.error());
    written.push_back(path);
  }
  return written;
}

}  // namespace yawscan::drivers
