// How well a 2D line map (core::map2d::LineMap) fits the simulated world's true walls
// (walls.json) and how far its robot path is from the true one (trajectory.csv): coverage of the
// observable wall faces, spurious map length, endpoint errors, trajectory errors and NEES.
//
// Definitions (docs/cli.md "yawscanctl eval" repeats them):
//
// * True wall faces. Every solid piece of a wall's centreline (walls.json `segments`) is a box
//   `thickness_m` wide, extended by half the thickness at a polyline joint as the simulator's mesh
//   is; its two long sides are the wall's faces, its free ends (a wall's end, the side of a door or
//   window) are reveals. Every face is cut where it lies inside another wall's box, and faces that
//   continue each other in line are joined: what is left is the outline of the walls in plan. By
//   default every opening is a gap (walls.json's cut); with `scan_height_m` H the plan is the
//   world's cut at height H: a wall not spanning H is left out, an opening is a gap only where
//   sill < H - base < head. People, boxes and other furniture are not walls.
// * Observable length. Each long face (reveals are not required) is sampled every
//   `sample_step_m` (the centres of equal bins, each standing for its bin's length). A sample is
//   observable when, from one of the true base positions (trajectory.csv, one every
//   `viewpoint_step_m` of travel, the first and the last), it lies on the face's front side,
//   within `max_range_m`, and the straight 2D line to it crosses no wall face (walls occlude;
//   furniture and people do not in plan: a virtual scan sees past them). With the world's mesh
//   (world_mesh.ply) and the scanner's true positions (trajectory.csv x_m, y_m, z_m), and
//   `occlusion` on, such a viewpoint must also see the sample in 3D within the virtual scan's
//   band: the segment from the scanner to the face at one of `band_heights` heights evenly from
//   `band_min_z_m` to `band_max_z_m` above the base (both included; cut to the wall's own height)
//   crosses no surface of the world's mesh (shortened by `occlusion_margin_m` at the face; the
//   mesh has no people: they never hide a wall). A wall hidden at every height of the band (behind
//   shelves as tall as the band, in a room seen only through a door's gap) is not observable by any
//   virtual scan. The walls-only figures are kept (`observable_walls_only_length_m`,
//   `coverage_walls_only`).
// * coverage: the observable length whose samples lie within `tolerance_m` (perpendicular) of a
//   map segment at most `tolerance_deg` off the face's direction and whose extent covers the
//   sample's projection, over the observable length.
// * spurious: the map's length (sampled the same way) within `spurious_tolerance_m` and
//   `spurious_tolerance_deg` of no wall face (projection within the face's extent plus the same
//   margin), over the map's length. The tolerance is looser on purpose: a segment 5 cm off a wall
//   is inaccurate (no coverage), not spurious. For this test every window is solid (the wall below
//   its sill is a wall to a robot) and reveals count as faces; doors stay gaps.
// * endpoint errors: for every map segment endpoint within `endpoint_radius_m` of a true face
//   endpoint (a corner, a door's or window's edge, a wall's end), the distance to the nearest one.
// * Anchoring (default): the map is in the SLAM's frame (its odometry frame). So the map and the
//   path are first moved by A = T_true(t0) * estimate(t0)^-1 at the first path pose within the
//   trajectory (t0), and the odometry column by T_true(t0) * odometry(t0)^-1: the run starts at
//   the true pose, as the EKF's map frame is defined by its first pose.
// * trajectory errors: at every path pose within the trajectory's time span, |t_true - t_est| and
//   the yaw difference (the true yaw from the base rotation); RMS and max, for the SLAM's estimate
//   and for odometry alone.
// * NEES: e = (dx, dy, dyaw) with x_true = x_est ⊕ e (the error in the estimate's robot frame),
//   NEES = eᵀ P⁻¹ e with the pose's 3x3 covariance P; for the final pose (the last one within the
//   trajectory) against the chi-square 95 % bound for 3 dof (7.81), and its mean over every scored
//   pose whose P is positive definite.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "yawscan/core/error.hpp"
#include "yawscan/core/map2d/types.hpp"
#include "yawscan/eval/cloud_eval.hpp"
#include "yawscan/eval/truth_files.hpp"

namespace yawscan::eval {

// ---- walls.json --------------------------------------------------------------------------------

struct WallOpening {
  std::string kind;  // "door" or "window"
  double along_m = 0.0, width_m = 0.0, sill_m = 0.0, head_m = 0.0;
  Eigen::Vector2d from = Eigen::Vector2d::Zero(),
                  to = Eigen::Vector2d::Zero();  // on the centreline
};

struct WallSegment {
  Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::Zero();  // centreline
};

struct TrueWall {
  std::size_t id = 0;
  std::string material;
  double base_z_m = 0.0, height_m = 0.0, thickness_m = 0.0;
  std::vector<Eigen::Vector2d> polyline;  // closed: the first point repeated at the end
  std::vector<WallSegment> segments;      // solid pieces, openings cut out
  std::vector<WallOpening> openings;
};

struct TrueWalls {
  std::string world;
  std::vector<TrueWall> walls;
};

// walls.json as world::walls_json writes it (docs/worlds.md "Ground truth"). Refusals are kParse
// "NAME: reason" (with the JSON path of the bad value, e.g. `walls[2].segments[0].from`).
core::Expected<TrueWalls> parse_walls_json(std::string_view text,
                                           const std::string& name_for_errors);

// ---- wall faces --------------------------------------------------------------------------------

// One vertical face of the walls in plan, seen from the side `normal` points to.
struct WallFace {
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::UnitY();  // unit, out of the wall
  std::size_t wall = 0;  // index into TrueWalls::walls (the first, for joined faces)
  bool reveal = false;   // a wall's free end or an opening's side (thickness_m long)
  double length() const { return (b - a).norm(); }
};

struct WallFaceOptions {
  std::optional<double> scan_height_m;  // nullopt: every wall, every opening a gap
  bool close_windows = false;           // every window solid, whatever the height
};

// The outline of the walls in plan, as defined at the top of this file.
std::vector<WallFace> wall_faces(const TrueWalls& walls, const WallFaceOptions& options = {});

// ---- the ground truth a 2D map is scored against --------------------------------------------

struct Map2dTruth {
  TrueWalls walls;
  Trajectory trajectory;
  std::vector<Triangle> mesh;  // the world's surfaces (empty: occlusion in plan by walls only)
};

// DIR/walls.json and DIR/trajectory.csv, both required (kNotFound / kPermission / kIo when one
// cannot be read, kParse "PATH...: reason" when it is malformed); DIR/world_mesh.ply when there
// and `with_mesh` (for occlusion; a malformed one is an error too).
core::Expected<Map2dTruth> load_map2d_truth(const std::string& dir, bool with_mesh = true);

// ---- scoring -----------------------------------------------------------------------------------

// The chi-square 95 % quantile for 3 degrees of freedom.
inline constexpr double kNees95Bound3Dof = 7.8147;

struct Map2dEvalConfig {
  double sample_step_m = 0.05;
  double max_range_m = 8.0;
  double viewpoint_step_m = 0.25;
  double tolerance_m = 0.03;
  double tolerance_deg = 2.0;
  double spurious_tolerance_m = 0.10;
  double spurious_tolerance_deg = 5.0;
  double endpoint_radius_m = 0.3;
  std::optional<double> scan_height_m;  // see WallFaceOptions
  bool anchor = true;
  // Observability in 3D within the virtual scan's band (top of this file; map2d.min_z_m and
  // map2d.max_z_m, above the base origin).
  bool occlusion = true;
  double band_min_z_m = 0.3;
  double band_max_z_m = 2.2;
  int band_heights = 8;
  double occlusion_margin_m = 0.05;
};

// One estimate of the path (the SLAM's or odometry's) against the truth.
struct PathErrors {
  std::size_t count = 0;  // poses scored; the rest are 0 when it is 0
  double rms_m = 0.0, max_m = 0.0, yaw_rms_rad = 0.0;
  double final_m = 0.0, final_yaw_rad = 0.0;  // at the last scored pose
};

struct Map2dEval {
  std::string world;  // walls.json's "world"
  std::size_t features = 0;
  double map_length_m = 0.0;
  double observable_length_m = 0.0;
  double covered_length_m = 0.0;
  double coverage = 0.0;   // covered / observable; 0 when nothing is observable
  bool occlusion = false;  // observability in 3D within the band (else in plan, walls only)
  double observable_walls_only_length_m = 0.0;  // in plan, walls only (= observable without)
  double coverage_walls_only = 0.0;
  double spurious_length_m = 0.0;
  double spurious = 0.0;          // spurious / map length; 0 for an empty map
  std::size_t endpoints = 0;      // 2 per feature
  DistanceStats endpoint_errors;  // of those within endpoint_radius_m of a true face endpoint
  std::size_t path_poses = 0;
  std::size_t path_poses_scored = 0;  // within the trajectory's time span
  bool anchored = false;
  core::map2d::Pose2 anchor;  // A (identity when not anchored)
  PathErrors slam, odometry;
  std::optional<double> final_nees;  // nullopt: no scored pose, or its P is not positive definite
  bool consistent = false;           // final_nees <= kNees95Bound3Dof
  std::optional<double> nees_mean;   // over nees_poses
  std::size_t nees_poses = 0;        // scored poses with a positive definite P
  double nees_within_bound = 0.0;    // the fraction of nees_poses with NEES <= the bound

  // Where the figures come from, for pictures (map2d_eval_svg): every observable wall sample and
  // whether a map segment covered it; every map sample and whether it was spurious; the map's
  // segments (anchored, world frame).
  struct Sample {
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    bool ok = false;  // covered (wall samples); matched a wall (map samples)
  };
  std::vector<Sample> wall_samples, map_samples;
  std::vector<WallSegment> segments;
};

// The figures as `yawscanctl eval map2d` reports them, in its order and with its keys
// (docs/cli.md "yawscanctl eval"): a count, a number (nullopt: n/a, e.g. no NEES), a flag or a
// text. For other reports of the same figures (the demo's eval.json).
struct Map2dReportItem {
  std::string key;
  std::variant<std::size_t, std::optional<double>, bool, std::string> value;
};
std::vector<Map2dReportItem> map2d_report(const Map2dEval& e);

class Map2dEvaluator;

// A picture of one evaluation (`yawscanctl eval map2d --svg`): the true wall faces (grey where no
// true pose could observe them), observable wall samples green where covered and red where not,
// the map's segments (blue; their spurious samples orange), the true path (thin black). North up,
// `px_per_m` pixels per metre.
std::string map2d_eval_svg(const Map2dEvaluator& evaluator, const Map2dEval& e,
                           double px_per_m = 40.0);

class Map2dEvaluator {
 public:
  // Builds the faces and finds what the trajectory could observe, once.
  explicit Map2dEvaluator(Map2dTruth truth, Map2dEvalConfig config = {});

  // Scores one map. Errors (kInvalidArgument): no trajectory; anchoring without a path pose
  // within the trajectory's time span.
  core::Expected<Map2dEval> evaluate(const core::map2d::LineMap& map) const;

  const std::vector<WallFace>& faces() const { return faces_; }  // reveals included
  double observable_length_m() const { return observable_total_m_; }
  double observable_length_m(std::size_t face) const { return observable_m_.at(face); }
  std::size_t viewpoints() const { return viewpoints_.size(); }
  bool occlusion() const { return occlusion_; }  // in 3D within the band (mesh and scanner known)
  const Map2dEvalConfig& config() const { return config_; }
  const Map2dTruth& truth() const { return truth_; }

 private:
  struct Sample {
    Eigen::Vector2d p;
    double weight_m;
    std::size_t face;
    bool in_band = true;  // observable in 3D within the band too (always, without occlusion)
  };

  Map2dEvalConfig config_;
  Map2dTruth truth_;
  std::vector<WallFace> faces_;           // at the scan height: coverage, occlusion, corners
  std::vector<WallFace> spurious_faces_;  // windows closed
  std::vector<Eigen::Vector2d> viewpoints_;
  std::vector<Eigen::Vector3d> scanners_;  // per viewpoint: the scanner, for occlusion
  std::vector<double> base_z_;             // per viewpoint: the base's height
  bool occlusion_ = false;
  std::vector<Sample> observable_;    // the samples of faces_ observable in plan (walls only)
  std::vector<double> observable_m_;  // per face, in band
  double observable_total_m_ = 0.0;   // in band
  double observable_walls_only_m_ = 0.0;
};

}  // namespace yawscan::eval
