// The hello's description (see header).
#include "yawscan/drivers/stream/stream_description.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

namespace yawscan::drivers::stream {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using nlohmann::json;

// `key` of `object` when it is there with the right type; an error when the type is wrong.
template <class T>
core::Expected<void> read(const json& object, const char* key, T& out) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return {};
  const bool ok = std::is_same_v<T, std::string> ? it->is_string() : it->is_number();
  if (!ok) {
    return core::make_error(core::ErrorCode::kParse,
                            std::string("stream description: '") + key + "' is " + it->type_name() +
                                ", expected " +
                                (std::is_same_v<T, std::string> ? "a string" : "a number"));
  }
  out = it->get<T>();
  return {};
}

const json& member(const json& object, const char* key) {
  static const json empty = json::object();
  const auto it = object.find(key);
  return it != object.end() && it->is_object() ? *it : empty;
}

}  // namespace

core::Expected<StreamDescription> parse_description(std::string_view text) {
  const json j = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) {
    return core::make_error(core::ErrorCode::kParse,
                            "stream description: the hello's description is not a JSON object");
  }
  StreamDescription d;
  const json& sensor = member(j, "sensor");
  const json& pattern = member(j, "pattern");
  const json& mount = member(j, "mount");
  double drive[3] = {0.0, 0.0, 0.0}, lms[3] = {0.0, 0.0, 0.0};
  double yaw = 0.0, roll = 0.0, pitch = 0.0;
  for (auto r : {read(j, "daemon", d.daemon), read(sensor, "model", d.model),
                 read(sensor, "variant", d.variant), read(sensor, "fov_deg", d.fov_deg),
                 read(sensor, "resolution_deg", d.resolution_deg),
                 read(sensor, "line_rate_hz", d.line_rate_hz), read(pattern, "name", d.pattern),
                 read(pattern, "drive_step_deg", d.drive_step_deg),
                 read(mount, "drive_x_m", drive[0]), read(mount, "drive_y_m", drive[1]),
                 read(mount, "drive_z_m", drive[2]), read(mount, "drive_yaw_deg", yaw),
                 read(mount, "axis_roll_deg", roll), read(mount, "axis_pitch_deg", pitch),
                 read(mount, "lms_x_m", lms[0]), read(mount, "lms_y_m", lms[1]),
                 read(mount, "lms_z_m", lms[2]), read(mount, "range_bias_m", d.mount.range_bias_m),
                 read(mount, "zero_offset_deg", d.zero_offset_deg)}) {
    if (!r) return tl::unexpected(r.error());
  }
  if (d.pattern != "yawing" && d.pattern != "yawing_top") {
    return core::make_error(
        core::ErrorCode::kParse,
        "stream description: unknown pattern '" + d.pattern + "' (expected yawing or yawing_top)");
  }
  // As daemon/scanner_setup.cpp scanner_mount(): translation, then roll, pitch, yaw.
  d.mount.pattern =
      d.pattern == "yawing_top" ? core::ScanPattern::kYawingTop : core::ScanPattern::kYawing;
  d.mount.drive_in_base = Eigen::Translation3d(drive[0], drive[1], drive[2]) *
                          Eigen::AngleAxisd(roll * kDeg, Eigen::Vector3d::UnitX()) *
                          Eigen::AngleAxisd(pitch * kDeg, Eigen::Vector3d::UnitY()) *
                          Eigen::AngleAxisd(yaw * kDeg, Eigen::Vector3d::UnitZ());
  d.mount.lms_in_drive = {lms[0], lms[1], lms[2]};
  if (const auto it = j.find("frames"); it != j.end() && it->is_array()) {
    for (const auto& f : *it)
      if (f.is_string()) d.frames.push_back(f.get<std::string>());
  }
  return d;
}

std::uint16_t beam_index(const StreamDescription& d, double phi_rad) {
  if (!(d.resolution_deg > 0.0) || !std::isfinite(phi_rad)) return 0;
  const double i = std::round((phi_rad / kDeg - (90.0 - d.fov_deg / 2.0)) / d.resolution_deg);
  return static_cast<std::uint16_t>(std::clamp(i, 0.0, 65535.0));
}

}  // namespace yawscan::drivers::stream
