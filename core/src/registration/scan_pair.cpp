#include "yawscan/core/registration/scan_pair.hpp"

#include <algorithm>
#include <vector>

namespace yawscan::core::registration {

bool has_intensities(const Cloud& cloud) {
  return std::any_of(cloud.intensity.begin(), cloud.intensity.end(),
                     [](float i) { return i != 0.0f; });
}

std::vector<Eigen::Vector3f> scanner_positions(const Cloud& cloud) {
  const Eigen::Isometry3d& drive = cloud.mount.drive_in_base;
  const Eigen::Vector3f fixed = (cloud.origin.isometry() * drive).translation().cast<float>();
  std::vector<Eigen::Vector3f> per_line(cloud.track.size());
  for (std::size_t l = 0; l < per_line.size(); ++l)
    per_line[l] = (cloud.track[l].isometry() * drive).translation().cast<float>();
  std::vector<Eigen::Vector3f> out(cloud.size(), fixed);
  for (std::size_t i = 0; i < out.size() && i < cloud.line.size(); ++i)
    if (cloud.line[i] < per_line.size()) out[i] = per_line[cloud.line[i]];
  return out;
}

PairResult register_pair(const Cloud& reference, const Cloud& reading, const PairConfig& config,
                         const std::optional<Eigen::Isometry3d>& guess) {
  const Eigen::Isometry3d ref_origin = reference.origin.isometry();
  const Eigen::Isometry3d read_origin = reading.origin.isometry();
  const Eigen::Isometry3d g = guess.value_or(Eigen::Isometry3d::Identity());
  // world guess = ref_origin * local guess * read_origin^-1
  const Eigen::Isometry3d world_guess =
      config.frame == PairFrame::kWorld ? g : ref_origin * g * read_origin.inverse();

  PairResult out;
  out.intensity_used =
      config.use_intensity && has_intensities(reference) && has_intensities(reading);
  const PointsView ref_points = world_points(reference, out.intensity_used);
  const PointsView read_points = world_points(reading, out.intensity_used);

  std::vector<std::uint32_t> selected;
  // The scanner's centre and turning axis: the drive frame on the robot (identity for files).
  const Eigen::Isometry3d drive = read_origin * reading.mount.drive_in_base;
  const Eigen::Vector3f origin = drive.translation().cast<float>();
  const Eigen::Vector3f axis = (drive.linear().cast<float>() * config.turning_axis).normalized();
  out.selection = select_points(read_points, origin, axis, config.selection, selected);

  if (selected.empty()) {
    out.icp.transform = world_guess;  // nothing to register: not converged, the guess stands
  } else {
    Icp icp(config.icp);
    std::vector<std::uint32_t> model;
    if (config.model_voxel_m > 0.0) {
      model.resize(reference.size());
      for (std::size_t i = 0; i < model.size(); ++i) model[i] = std::uint32_t(i);
      thin_by_voxel(ref_points, float(config.model_voxel_m), model);
    }
    std::vector<Eigen::Vector3f> ref_views, read_views;
    if (config.icp.same_side) {
      ref_views = scanner_positions(reference);
      read_views = scanner_positions(reading);
    }
    icp.set_model(ref_points, model, ref_views);
    out.icp = icp.align(read_points, selected, world_guess, config.bounds,
                        read_origin.translation(), read_views);
  }
  out.reading_pose = out.icp.transform * read_origin;
  if (config.frame == PairFrame::kLocal)
    out.icp.transform = ref_origin.inverse() * out.icp.transform * read_origin;
  return out;
}

}  // namespace yawscan::core::registration
