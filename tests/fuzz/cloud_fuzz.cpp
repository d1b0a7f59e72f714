// libFuzzer target: every cloud reader on arbitrary bytes; the first byte picks a pose text (5),
// a slam6D .frames file (6), CSV (4), else
// (modulo 4, as the seeds were made) PLY, PCD, a 3DTK scan (fixed pose) or a 3DTK pose + scan
// (split at the first NUL). Readers refuse with a message or return a consistent cloud, which
// then encodes and reads back in every format.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "yawscan/core/formats/cloud_format.hpp"
#include "yawscan/core/formats/csv.hpp"
#include "yawscan/core/formats/pcd.hpp"
#include "yawscan/core/formats/ply.hpp"
#include "yawscan/core/formats/pose_text.hpp"
#include "yawscan/core/formats/three_dtk.hpp"

using namespace yawscan::core;
using namespace yawscan::core::formats;

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

void check_consistent(const Cloud& c) {
  const std::size_t n = c.size();
  check(c.y.size() == n && c.z.size() == n && c.sx.size() == n && c.sy.size() == n &&
        c.sz.size() == n && c.range_m.size() == n && c.theta_rad.size() == n &&
        c.phi_rad.size() == n && c.intensity.size() == n && c.time_ns.size() == n &&
        c.line.size() == n && c.beam.size() == n);
  check(std::fabs(c.origin.rotation.norm() - 1.0) < 1e-6);
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Text keeps a NaN's sign but not its payload.
bool same_values(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) ? !std::isnan(b[i]) || std::signbit(a[i]) != std::signbit(b[i])
                         : std::memcmp(&a[i], &b[i], sizeof(float)) != 0)
      return false;
  }
  return true;
}

// What a reader accepted, every writer must write so that its reader takes it back.
void check_round_trips(const Cloud& c) {
  // 3DTK stores the origin in cm: a translation near the double limit does not survive it.
  const bool tdtk_ok =
      c.origin.translation.allFinite() && c.origin.translation.cwiseAbs().maxCoeff() < 1e300;
  for (auto format : kCloudFormats) {
    const auto files = encode_cloud(c, format);
    Expected<Cloud> back;
    switch (format) {
      case CloudFormat::kPly:
      case CloudFormat::kPlyAscii:
        back = decode_ply(files.at(0).bytes);
        break;
      case CloudFormat::kPcd:
      case CloudFormat::kPcdAscii:
        back = decode_pcd(files.at(0).bytes);
        break;
      case CloudFormat::k3dtk:
      case CloudFormat::k3dtkReflectance:
        if (!tdtk_ok) continue;
        back = decode_3dtk(files.at(0).bytes, files.at(1).bytes);
        break;
      case CloudFormat::kCsv:
        back = decode_csv(files.at(0).bytes);
        break;
    }
    check(back.has_value());
    check(back->size() == c.size());
    check_consistent(*back);
    if (format == CloudFormat::kPly) {
      check(same_bits(back->x, c.x) && same_bits(back->sz, c.sz) &&
            same_bits(back->intensity, c.intensity) && same_bits(back->line, c.line) &&
            same_bits(back->beam, c.beam) && back->track.size() == c.track.size() &&
            back->index == c.index && back->dropped == c.dropped);
    }
    if (format == CloudFormat::kCsv) {
      check(same_values(back->x, c.x) && same_values(back->sz, c.sz) &&
            same_values(back->phi_rad, c.phi_rad) && same_bits(back->time_ns, c.time_ns) &&
            same_bits(back->line, c.line) && same_bits(back->beam, c.beam) &&
            back->index == c.index && back->dropped == c.dropped);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] == 5 || data[0] == 6) {  // the pose texts: a pose or nothing, never a crash
    const auto pose = data[0] == 5 ? parse_pose_text(bytes) : decode_3dtk_frames(bytes);
    if (!pose) {
      check(pose.error().code == ErrorCode::kParse && !pose.error().message.empty());
      return 0;
    }
    check(pose->matrix().allFinite());
    check(std::fabs(pose->linear().determinant() - 1.0) < 1e-6);
    if (data[0] == 5) {
      const auto again = parse_pose_text(format_pose_text(*pose));
      check(again && again->isApprox(*pose, 1e-6));
    }
    return 0;
  }
  Expected<Cloud> cloud;
  switch (data[0] == 4 ? 4 : data[0] % 4) {
    case 0:
      cloud = decode_ply(bytes);
      break;
    case 1:
      cloud = decode_pcd(bytes);
      break;
    case 2:
      cloud = decode_3dtk(bytes, "0 0 0\n0 0 0\n");
      break;
    case 4:
      cloud = decode_csv(bytes);
      break;
    default: {
      const std::size_t nul = bytes.find('\0');
      if (nul == std::string_view::npos) return 0;
      cloud = decode_3dtk(bytes.substr(nul + 1), bytes.substr(0, nul));
    }
  }
  if (!cloud) {
    check(cloud.error().code == ErrorCode::kParse && !cloud.error().message.empty());
    return 0;
  }
  check_consistent(*cloud);
  check_round_trips(*cloud);
  return 0;
}
