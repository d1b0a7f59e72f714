// Scoring a reconstruction run (yawscanctl eval reconstruct, docs/reconstruction.md
// "Evaluation"): each scan's registered pose against its true pose; and the surface coverage,
// paper 000's criterion — the true mesh sampled every `sample_spacing_m`, a sample *visible* when
// some position the robot could stand at (a grid of viewpoints at the scanner's height, clear of
// the surfaces by the robot's radius, reachable from the first scan's position) sees it within
// max_range_m and at least min_incidence_deg off edge-on (a desk's top at the scanner's height
// returns nothing from anywhere); *covered* when a model point lies within `within_m`; covered
// *from two directions* when two scans with a point that close saw it from directions at least
// `min_direction_deg` apart. Fractions are of the visible area. The same split by kind of surface:
// the floor, the ceiling, and walls and objects (the rest) — by the mesh's object ids where it has
// them, else horizontal faces up to floor_band_m above the first pose's floor and from
// ceiling_above_m above it (a table's top is an object).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/error.hpp"
#include "yawscan/eval/truth_files.hpp"

namespace yawscan::eval {

struct ReconstructEvalConfig {
  double within_m = 0.03;
  double sample_spacing_m = 0.1;
  double view_spacing_m = 0.5;
  double scanner_height_m = 0.75;  // the default mount's drive centre above the floor
  double robot_radius_m = 0.3;
  double max_range_m = 20.0;
  double min_direction_deg = 20.0;
  double min_incidence_deg = 5.0;  // between the line of sight and the surface
  double floor_band_m = 0.05;      // the kinds by height, for meshes without object ids
  double ceiling_above_m = 2.0;
  bool keep_uncovered = false;  // ReconstructEval::uncovered
};

enum class SurfaceKind : int { kFloor = 0, kCeiling = 1, kWallsAndObjects = 2 };
const char* to_string(SurfaceKind k);

struct SurfaceCoverage {
  double visible_m2 = 0.0, covered_m2 = 0.0, two_directions_m2 = 0.0;
};

struct ScanPoseError {
  int scan = 0;
  double translation_m = 0.0;
  double yaw_deg = 0.0;
};

struct ReconstructEval {
  std::vector<ScanPoseError> poses;
  double mean_translation_m = 0.0, max_translation_m = 0.0, max_yaw_deg = 0.0;
  double surface_area_m2 = 0.0, visible_area_m2 = 0.0;
  double covered = 0.0;         // fraction of the visible area
  double two_directions = 0.0;  // fraction of the visible area
  // covered_after[k]: the fraction covered by scans 0..k (the same gauge as `covered`).
  std::vector<double> covered_after;
  std::array<SurfaceCoverage, 3> by_kind;  // indexed by SurfaceKind
  std::vector<Eigen::Vector3d> uncovered;  // the visible samples not covered (keep_uncovered)
  std::size_t samples = 0, visible_samples = 0, viewpoints = 0;
  int scans = 0;
};

// `model`: the registered scans (world frame); `registered`: each scan's registered base pose
// (its scanner is taken scanner_height_m above it); `truth`: each scan's true base pose (the
// first one also seeds the viewpoints).
ReconstructEval evaluate_reconstruction(const TruthMesh& mesh,
                                        const std::vector<Eigen::Isometry3d>& truth,
                                        const std::vector<Eigen::Isometry3d>& registered,
                                        const std::vector<core::Cloud>& model,
                                        const ReconstructEvalConfig& config = {});

// scan_poses.csv (ground_truth/, sim/reconstruct_files.hpp): the true pose per scan.
core::Expected<std::vector<Eigen::Isometry3d>> parse_scan_poses_csv(std::string_view text,
                                                                    const std::string& name);

}  // namespace yawscan::eval
