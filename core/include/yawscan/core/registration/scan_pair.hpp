// Registration of one scan against another as the tools and the reconstruction loop use it:
// point selection on the reading (§3.1), then ICP (§3.2) with the odometry's guess, in the frame
// the caller names. Pure: clouds in, a plain result out.
//
// Frames: kWorld registers the clouds' points as stored (a 3DTK scan with its .pose applied, a
// daemon cloud in the odometry frame); the guess then corrects the stored poses (identity: trust
// them). kLocal treats each cloud in its own scan frame (its origin); the guess is the reading
// scan's pose in the reference scan's frame (identity: no odometry at all). Internally both run
// on the stored points (no copies); the transforms are converted.
#pragma once

#include <optional>
#include <vector>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/registration/icp.hpp"
#include "yawscan/core/registration/point_selection.hpp"

namespace yawscan::core::registration {

enum class PairFrame { kWorld, kLocal };

struct PairConfig {
  PairFrame frame = PairFrame::kWorld;
  IcpConfig icp;
  OdometryBounds bounds;
  PointSelectionConfig selection;
  double model_voxel_m = 0.0;  // > 0: the model thinned to one point per cube of this edge
  // The scanner's turning axis in its scan frame: z for yawing scanners (the daemon's), the
  // lateral axis (y) for nodding ones such as 3DTK's Kurt3D.
  Eigen::Vector3f turning_axis = Eigen::Vector3f::UnitZ();
  // false: ignore intensities (sources without them read as all 0 and are detected as such).
  bool use_intensity = true;
};

struct PairResult {
  IcpResult icp;                   // icp.transform: reading -> reference, in config.frame
  Eigen::Isometry3d reading_pose;  // the reading scan's origin in the reference's world frame
  PointSelectionStats selection;
  bool intensity_used = false;
};

// `guess`: reading -> reference in config.frame; identity when absent.
PairResult register_pair(const Cloud& reference, const Cloud& reading, const PairConfig& config,
                         const std::optional<Eigen::Isometry3d>& guess = std::nullopt);

// Each point's scanner position in the cloud's world frame: the base's pose at the point's line
// (the track) through the mount's drive frame; the origin's where the track has no such line.
std::vector<Eigen::Vector3f> scanner_positions(const Cloud& cloud);

// True when any intensity is non-zero (3DTK "uos" and xyz-only files read as all zero).
bool has_intensities(const Cloud& cloud);

}  // namespace yawscan::core::registration
