// Scan registration by ICP (paper 000 §3, §3.2): the rigid transform T that maps a reading scan
// into a model (reference) scan's frame, min_T sum_i |M_i - T D_i|^2 over correspondences found in
// a KD-tree (nanoflann) and solved in closed form (SVD of the cross-covariance, or the
// point-to-plane normal equations: IcpUpdate), iterated until the update is below a threshold.
//
// kModified is the paper's method: the odometry's guess and its error bounds gate each
// correspondence — intensity difference <= epsilon; the model point inside the region the bounds
// allow for that reading point; the error vector's size within what the bounds allow, and its
// direction consistent with them (a Mahalanobis test in the covariance the bounds span, so a
// planar robot's correspondences cannot pull the scan up or down). Reading points without a
// correspondence are dropped. kPlain is classic point-to-point ICP (nearest neighbour within a
// fixed distance), the baseline. The forms chosen for the bounds: docs/registration.md.
//
// One verb after the model is set: align(). The model's KD-tree is built once by set_model() and
// reused for any number of readings. Not thread-safe; no I/O.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "yawscan/core/registration/points_view.hpp"

namespace yawscan::core::registration {

enum class IcpMode { kModified, kPlain };

// The update each iteration solves in closed form. kSvd: the rigid transform that moves the
// reading points onto their pairs (Arun/Horn; the paper's), a pair on a tangent plane being the
// foot of the point on it. The feet move with the points along the plane and hold them there:
// along a corridor the walls' pairs outweigh the few that fix its length, and each update covers
// only that few's share of the error (12 cm along the office's corridor: 3 cm left after 150
// iterations). kPlane: the point-to-plane step (Chen & Medioni), the 6 x 6 normal equations of
// the distances to the tangent planes (and to the samples where no plane is known) linearised in
// a small turn and shift, which the walls do not hold along their planes.
enum class IcpUpdate { kSvd, kPlane };

struct IcpConfig {
  IcpMode mode = IcpMode::kModified;
  int max_iterations = 100;             // the size gate's three floors (below) each converge
  double translation_epsilon_m = 1e-4;  // converged when an update moves less than this ...
  double rotation_epsilon_rad = 1e-4;   // ... and turns less than this (0.006 deg)
  double max_distance_m = 0.5;          // kPlain: correspondence distance; kModified: unused
  // kModified: intensity gate |I_model - I_reading| <= epsilon (intensities 0..1); < 0 turns it
  // off, as does a side without intensities.
  double intensity_epsilon = 0.15;
  double noise_m = 0.03;  // range noise and surface sampling, added to every bound
  // kModified: after the first iteration the size gate shrinks to adaptive_sigmas x the last
  // RMS error, but never below a floor that starts at start_gate_m and halves each time the
  // updates converge, down to min_gate_m (converged there). The RMS is the well-fitted walls';
  // a floor at once at min_gate_m drops the few pairs that fix a corridor's length (a door's
  // frame 10 cm off) and the fit stays where the odometry left it (docs/registration.md).
  double adaptive_sigmas = 3.0;
  double start_gate_m = 0.2;
  double min_gate_m = 0.05;
  double direction_gate = 16.27;  // chi^2 (3 dof, 0.999) of the error vector in the bounds
  std::size_t min_correspondences = 20;
  // Besl & McKay's accelerated ICP: when two successive updates point the same way (within
  // accelerate_angle_rad in the 6-vector of translation and rotation) and shrink, the rest of
  // their geometric series is taken at once (at most accelerate_max x the last update). Point-to-
  // point ICP otherwise creeps along weakly constrained directions (a corridor's length).
  bool accelerate = true;
  double accelerate_angle_rad = 0.175;  // 10 deg
  double accelerate_max = 10.0;
  // The closest point on the model's surface rather than the nearest sample: each model point's
  // tangent plane (the PCA normal of its neighbours — in line and beam for an organised scan,
  // else its `normal_neighbours` nearest points — where they are thin
  // across compared with their narrower extent along the surface: lambda_min <=
  // max_thickness_ratio x lambda_mid, or — an organised scan's window — their RMS distance from
  // the plane within plane_noise_m and lambda_min <= noisy_thickness_ratio x lambda_mid) takes
  // the reading point's foot
  // on it as the correspondence; elsewhere (edges, clutter) the sample itself. Removes the pull of
  // the samples' spacing along surfaces (for either update, IcpUpdate). kPlain never
  // projects (the point-to-point baseline). The noise's test: within 2-3 m of the scanner a
  // 5 x 5 window at 0.5 deg spans a few centimetres, and 1 cm of range noise made the ratio
  // refuse 83-100 % of a wall's points there; without normals the same-side gate passed them,
  // and a doorway's scan paired the room face of a 12 cm wall with the corridor face, turning
  // the fit 2 deg (docs/registration.md "Closest point on the surface"). Unorganised models
  // (files) keep the ratio alone: with the noise's test a 3DTK outdoor pair registered 2.7 deg off.
  bool project_to_surface = true;
  IcpUpdate update = IcpUpdate::kSvd;
  int normal_neighbours = 8;
  double max_thickness_ratio = 0.02;
  double plane_noise_m = 0.015;
  double noisy_thickness_ratio = 0.25;
  // kModified, with the scanners' positions given (set_model's and align()'s `views`): a pair
  // only where the reading's scanner stands on the side of the model's surface its own scanner
  // saw. The two faces of one wall, seen from the rooms either side, are 10-15 cm apart and
  // otherwise pair up and pull the fit through the wall. A scanner within `same_side_cos` of the
  // surface's plane (cosine to its normal) decides nothing.
  bool same_side = true;
  double same_side_cos = 0.05;
  // With the same-side gate on, where the model's point has no side (no normal, or its own
  // scanner saw it edge-on): no pair when the two scanners see it from opposite half-spaces. Near
  // a door's jambs and along a wall seen edge-on such points paired, point to point, with the
  // wall's other face: the office's first stop past S1's door turned 2.3 deg on them at RMS
  // 1.6 cm (BENCHMARKS.md, session 20). Dropping every pair without a side instead lost the
  // constraints a corridor's length and the 3DTK hall scans rest on.
  bool unknown_side_unpaired = true;
};

// The odometry's error bounds around the guess (half-widths, treated as 3 sigma): the robot's
// horizontal and vertical position, its heading and its tilt (roll, pitch). "Up" is +z of the
// model frame.
struct OdometryBounds {
  double horizontal_m = 0.2;
  double vertical_m = 0.03;
  double yaw_rad = 0.087;   // 5 deg
  double tilt_rad = 0.035;  // 2 deg
};

struct IcpResult {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();  // reading -> model
  double rmse_m = 0.0;  // over the last iteration's correspondences
  int iterations = 0;
  int accelerations = 0;            // extrapolated updates (IcpConfig::accelerate)
  bool converged = false;           // false: max_iterations reached or too few correspondences
  std::size_t used = 0;             // reading points offered
  std::size_t correspondences = 0;  // in the last iteration
  // Rejections in the last iteration, by gate (kModified).
  std::size_t rejected_intensity = 0, rejected_region = 0, rejected_direction = 0,
              rejected_size = 0, rejected_side = 0;
};

class Icp {
 public:
  explicit Icp(const IcpConfig& config = {});
  ~Icp();
  Icp(Icp&&) noexcept;
  Icp& operator=(Icp&&) noexcept;

  // Copies the model points (all of them, or those at `selection`) into a packed array, builds
  // the KD-tree over them and (project_to_surface) their normals. `views`: each view point's
  // scanner position in the model frame (indexed as the view; empty: unknown), to which the
  // normals are turned (same_side).
  void set_model(const PointsView& model, std::span<const std::uint32_t> selection = {},
                 std::span<const Eigen::Vector3f> views = {});
  std::size_t model_size() const;

  // Registers the reading points at `selection` (all points when empty). `guess` is the
  // odometry's transform reading -> model; `pivot` the robot's position in the reading frame
  // (the heading and tilt errors turn about it); `views` each reading point's scanner position
  // in the reading frame (indexed as the view; empty: unknown, no same-side gate).
  IcpResult align(const PointsView& reading, std::span<const std::uint32_t> selection,
                  const Eigen::Isometry3d& guess, const OdometryBounds& bounds = {},
                  const Eigen::Vector3d& pivot = Eigen::Vector3d::Zero(),
                  std::span<const Eigen::Vector3f> views = {});

  const IcpConfig& config() const { return config_; }

 private:
  struct Tree;
  Eigen::Vector3f plane_normal(const Eigen::Vector3f* pts, std::size_t n, bool noisy) const;
  void tree_normals();
  bool grid_normals(const PointsView& model);  // false: not a plausible scan grid

  IcpConfig config_;
  std::vector<Eigen::Vector3f> model_;
  std::vector<float> model_intensity_;
  std::vector<Eigen::Vector3f> model_normal_;  // zero where the surface is not planar
  std::vector<std::uint8_t> model_facing_;   // the normal faces its scanner (empty: views unknown)
  std::vector<float> model_cos_;             // ... at this cosine of incidence (1 where not facing)
  std::vector<Eigen::Vector3f> model_view_;  // from the point to its scanner (views known)
  std::vector<std::uint32_t> model_source_;  // each model point's index in the view
  std::unique_ptr<Tree> tree_;
  // Per reading point, reused between calls: the odometry's prediction, the region radius and
  // the inverse covariance of the allowed error (upper triangle).
  struct Prior {
    Eigen::Vector3f predicted;
    float region_m;
    float info[6];
  };
  std::vector<Prior> priors_;
};

// The rigid transform minimising sum |m_i - (R d_i + t)|^2 from accumulated sums (Arun/Horn, SVD
// with the reflection fixed). Exposed for tests.
struct CorrespondenceSums {
  std::size_t n = 0;
  Eigen::Vector3d sum_d = Eigen::Vector3d::Zero(), sum_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_dm = Eigen::Matrix3d::Zero();  // sum d m^T
  double sum_sq = 0.0;                               // sum |m - d|^2
  void add(const Eigen::Vector3d& d, const Eigen::Vector3d& m);
};
Eigen::Isometry3d solve_rigid(const CorrespondenceSums& sums);

// The point-to-plane step from accumulated normal equations: the turn w about `centre` and the
// shift t minimising sum (n.(d + w x (d - c) + t - m))^2 over pairs on a plane of normal n plus
// sum |d + w x (d - c) + t - m|^2 over the others. Directions no pair constrains (a bare
// corridor's length) get no update. Exposed for tests.
struct PlaneSums {
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Matrix6 a = Matrix6::Zero();  // sum J^T J (turn; shift)
  Vector6 b = Vector6::Zero();  // sum J^T r
  void add_plane(const Eigen::Vector3d& d, const Eigen::Vector3d& m, const Eigen::Vector3d& n);
  void add_point(const Eigen::Vector3d& d, const Eigen::Vector3d& m);
};
Eigen::Isometry3d solve_plane(const PlaneSums& sums);

}  // namespace yawscan::core::registration
