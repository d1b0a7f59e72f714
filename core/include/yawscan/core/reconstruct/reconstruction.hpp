// The reconstruction loop's brain (paper 000 §2, §6): for each stop-and-scan cloud, mask the
// movers (§6.1), register it against the accepted scans nearest the odometry's guess (§3; the
// result is the robot's localised pose; a refused one keeps the odometry's), add it to the layered
// hexahedral map of all scans (§4.1; the paper's map is the instant scan's — one scan forgets what
// the others saw and the loop never ends, docs/reconstruction.md), merge
// that into the mobility grid, add a node to the topological map and choose the next scanning
// position (§4.2, §6.2) — or, as the baseline, the nearest frontier — and plan the path there.
// No I/O, threads or clocks: the caller scans, drives the path and calls add_scan() again, until
// a step says done. Every registered scan is kept (the model). The scans the turning scanner
// makes while the robot drives the path go to localise(): registered against the model like a
// stop's scan, they correct the pose the next guess chains from, and are not kept.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/dynamic_mask.hpp"
#include "yawscan/core/reconstruct/hex_map.hpp"
#include "yawscan/core/reconstruct/motion_grid.hpp"
#include "yawscan/core/reconstruct/next_position.hpp"
#include "yawscan/core/registration/scan_pair.hpp"

namespace yawscan::core::reconstruct {

enum class Strategy : std::uint8_t { kPaper, kFrontier };

// The modified ICP as the loop runs it: scans metres apart slide along corridors slowly, so more
// iterations than for consecutive scans while driving, and the point-to-plane update, which the
// walls do not hold along a corridor (IcpUpdate; the size gate's floor from 20 cm down, the
// default). Its intensity gate compares
// reflectivities (each echo over the cosine of its incidence, the same-side gate's geometry):
// raw echoes of a surface seen from directions tens of degrees apart differ by more than the gate
// and the pairs kept were a one-sided subset that turned the fit (docs/registration.md).
inline registration::PairConfig loop_registration() {
  registration::PairConfig c;
  c.icp.max_iterations = 150;
  c.icp.update = registration::IcpUpdate::kPlane;
  return c;
}

// The hexahedral map as the loop runs it: S on every 3rd cell (30 cm apart), which keeps one
// plan within 100 ms over 40 x 40 m (BENCHMARKS.md "Reconstruction").
inline HexMapConfig loop_hex_map() {
  HexMapConfig c;
  c.candidate_stride = 3;
  return c;
}

struct ReconstructionConfig {
  Strategy strategy = Strategy::kPaper;
  bool register_scans = true;  // false: the odometry's pose stands (to measure the planner alone)
  DynamicMaskConfig mask;
  registration::PairConfig registration = loop_registration();
  // A registration is refused (the odometry's guess stands) with fewer pairs or a larger RMS,
  // or when it moved the guess further than the odometry's error model allows (below). The
  // office's good fits have an RMS of 1.0-1.8 cm, its slides and aliases up to 4-5 cm; a good
  // stop's fit has 10-140k pairs, a good one on the way 5-40k, and fits on 447-2,244 pairs (a
  // scan that saw little of the model near it) were accepted 0.2-0.5 m off.
  std::size_t min_correspondences = 3000;
  double max_rmse_m = 0.025;
  HexMapConfig hex_map = loop_hex_map();
  PlannerConfig planner;
  // The planner's range cost (PlannerConfig::scan_cost_m) and going back by the path the robot
  // would drive on the mobility grid; false: by the straight line (a room behind a wall looks
  // near).
  bool plan_by_path = true;
  PathConfig path;
  FrontierConfig frontier;
  Eigen::Vector2d grid_min{-25, -25}, grid_max{25, 25};  // the mobility grid's extent (world)
  // The odometry's error grows with the path driven since the anchor (a refused scan's legs add
  // up) by this per metre (horizontal, vertical, yaw, tilt; grown_bounds()); the wide search's
  // bounds are registration.bounds plus that.
  registration::OdometryBounds bounds_per_m{0.05, 0.0, 0.0175, 0.0};
  // A coarse pass first, the reading thinned to cubes of this edge (its model to half this), then
  // the fine pass within fine_bounds about its result; 0: one pass, every selected point within
  // the search's bounds. The coarse pass fits against a thinned model point to point (RMS 4-7 cm
  // where right) and, on new ground, on a few hundred pairs: the office's scan on the way into N1
  // was put 16 cm and 1 deg off by it and the fine pass settled there (BENCHMARKS.md, session 20).
  double coarse_voxel_m = 0.0;
  registration::OdometryBounds fine_bounds{0.05, 0.02, 0.0175, 0.0087};  // after a coarse pass
  // A registration is accepted within what the odometry's error model allows
  // (plausible_bounds()): the drift of the pose the guess chains from relative to the
  // scans it is fitted to, plus bounds_per_m per metre since, plus this margin. A pose's drift
  // is its references' least plus its own fit's error: a stop's (mm in the office when right; a
  // wrong minimum 3 deg off on 4,453 pairs after a 1.5 m leg was accepted under the wide bounds
  // alone, and every later scan chained on it) or a scan's made on the way (3-13 cm off from the
  // motion within it). Returned to scans fitted long before, the drift since then widens them.
  registration::OdometryBounds stop_fit_bounds{0.03, 0.01, 0.0052, 0.0035};   // 3 cm, 0.3 deg
  registration::OdometryBounds drive_fit_bounds{0.10, 0.02, 0.0105, 0.0052};  // 10 cm, 0.6 deg
  registration::OdometryBounds accept_margin{0.05, 0.02, 0.0087, 0.0087};     // 5 cm, 0.5 deg
  // If nothing within fits, the wide search's result is taken within them, or outside them
  // (relocalised: the chain had gone wrong, or the robot is back among scans fitted long
  // before) when it fits better on at least this many pairs.
  std::size_t min_relocalisation_correspondences = 10000;
  int model_scans = 3;      // a scan registers against the nearest this many accepted ones
  int max_scans = 60;       // a safety stop (the loop stops by itself before)
  int max_rejections = 20;  // unreachable targets tried per step before stopping
  // A path longer than this is driven only this far, where the next scan is taken (and the
  // planner chooses again); 0: the whole path. Before the scans on the way were registered,
  // registrations after 15-19 m legs landed on aliases and 8 m legs kept them off; with them the
  // odometry's error is corrected every few metres, and the limit only added scans the planner
  // did not choose (BENCHMARKS.md, session 19: 41 / 49 / 41 scans against 35 / 33 / 35 over the
  // office's seeds 1-3, as well registered).
  double max_leg_m = 0.0;
  // localise(): a scan made while driving is registered once the odometry has run this far since
  // the last accepted registration (others only extend that path); 0: every one.
  double localise_every_m = 2.0;
  // A scan refused against the model_scans nearest is registered once more with the last scan
  // made on the way that was accepted, if that lies within this distance of its guess (m; 0:
  // never). New ground overlaps the stops little: one refused stop past a door left every later
  // scan there with nothing to fit (BENCHMARKS.md, session 20).
  double drive_reference_m = 6.0;
  // ... and so is a stop's accepted on fewer pairs than this, keeping the retry if it is accepted
  // on more within the plausible bounds: a stop on new ground was fitted 0.8 deg off on 4,749 pairs
  // against stops 7 m back, and every later scan chained on it (office, beta 3, seed 1;
  // BENCHMARKS.md, session 21).
  std::size_t weak_fit_pairs = 10000;
  // replan(): the robot's centre keeps this far from what the sonar saw in the way (its radius
  // and a cell: the echo is the near side of a person or a leg).
  double obstacle_radius_m = 0.4;
};

// Why a step ended the loop.
enum class StopReason : std::uint8_t {
  kNone,         // not done
  kNoOpenTree,   // the planner: no open tree (frontier: no frontier) left
  kUnreachable,  // every target tried this step was unreachable
  kMaxScans,     // the safety stop
  kOutsideMap,   // the registered pose left the mapped area
};
const char* to_string(StopReason r);

struct ReconstructionStep {
  int scan = 0;                           // index of the scan just added
  Eigen::Isometry3d pose;                 // its registered (localised) base pose
  Eigen::Isometry3d guess;                // the odometry's, chained from the last registration
  registration::PairResult registration;  // empty for the first scan
  bool registered = false;  // false: first scan, or refused (the odometry's pose kept)
  // How far `pose` may have drifted from the first scan's frame (a reference's: the first and the
  // registered ones; a refused scan's is its anchor's, which the odometry's error since adds to).
  registration::OdometryBounds drift{0, 0, 0, 0};
  // The bounds the registration was accepted within (plausible_bounds()), or refused outside.
  registration::OdometryBounds plausible{0, 0, 0, 0};
  // The registration's result (kept or refused) lies within `plausible`; false for the first
  // scan and without registration.
  bool within_bounds = false;
  // Accepted outside them: nothing within fitted (ReconstructionConfig::
  // min_relocalisation_correspondences).
  bool relocalised = false;
  // Accepted only with the last accepted scan made on the way as a reference too
  // (ReconstructionConfig::drive_reference_m).
  bool drive_reference = false;
  std::size_t masked = 0;             // points removed as movers
  Plan plan;                          // the chosen position (plan.decision: how)
  std::vector<Eigen::Vector2d> path;  // to it, from the registered position
  int rejected = 0;                   // targets dropped as unreachable this step
  bool done = false;                  // stop_reason says why
  StopReason stop_reason = StopReason::kNone;
};

// What localise() made of a scan taken while driving.
struct Localisation {
  Eigen::Isometry3d pose;                 // its origin's registered pose (the guess if refused)
  registration::PairResult registration;  // empty when not tried
  bool tried = false;                     // false: too close to the last accepted registration
  bool registered = false;                // accepted: the next guesses chain from `pose`
  bool within_bounds = false;
  bool relocalised = false;
  bool drive_reference = false;
  registration::OdometryBounds drift{0, 0, 0, 0}, plausible{0, 0, 0, 0};  // as ReconstructionStep's
};

class Reconstruction {
 public:
  explicit Reconstruction(ReconstructionConfig config);

  // `scan` in the odometry's world frame (origin and points), as the assembler made it.
  ReconstructionStep add_scan(const Cloud& scan);
  // A scan made while driving the last step's path, in the odometry's world frame (its origin:
  // the pose at its reference time, best its middle; its track: one odometry pose per line, in
  // order): registered against
  // the accepted scans as add_scan() does, its pose, if accepted, is where the next guess chains
  // from. Neither kept in the model nor mapped.
  Localisation localise(const Cloud& scan);
  // The sonar stopped the robot on the last step's path at `from` (the registered frame), with
  // `reached` of the waypoints of the path it drives passed (the step's, or the last replan()'s;
  // PathFollower::next_waypoint()): a path from there to the step's goal round `obstacles`
  // (ReconstructionConfig::obstacle_radius_m), or none — then the leg is abandoned (below; none
  // also when no step planned a path). The track the next add_scan() marks free is what was
  // driven.
  std::optional<std::vector<Eigen::Vector2d>> replan(const Eigen::Vector2d& from,
                                                     std::size_t reached,
                                                     const std::vector<Eigen::Vector2d>& obstacles);
  // The robot gives up the last step's path at `from` (as replan()'s): its target is never
  // proposed again, and the robot scans where it stands.
  void abandon_leg(const Eigen::Vector2d& from, std::size_t reached);
  // Back the way the robot came to where it stands (the last scan's): from `from` along the path
  // it drove there, reversed, for up to `length_m` (that track is free: it drove it); empty when it
  // came by no path. For a robot the sonar stops on every way out (under a desk, the laser's scans
  // seeing the top from beneath only).
  std::vector<Eigen::Vector2d> retreat(const Eigen::Vector2d& from, double length_m) const;

  const std::vector<Cloud>& model() const { return model_; }  // registered, masked
  const std::vector<Eigen::Isometry3d>& poses() const { return poses_; }
  // Per scan: whether later scans register against it (the first and the accepted ones).
  const std::vector<bool>& references() const { return reference_; }
  const TopologicalMap& topology() const { return topology_; }
  const MotionGrid& grid() const { return grid_; }
  const HexMap& last_hex_map() const { return hex_; }
  const ReconstructionConfig& config() const { return config_; }

 private:
  ReconstructionConfig config_;
  TopologicalMap topology_;
  MotionGrid grid_;
  std::optional<HexMapAccumulator> accumulator_;
  HexMap hex_;
  std::vector<Cloud> model_;
  std::vector<Eigen::Isometry3d> poses_;
  // A registration's result: the reading's pose found, whether it is accepted, and within bounds.
  // If accepted, its drift (its references' least plus `fit`), and the bounds it was judged by.
  struct Registered {
    registration::PairResult result;
    bool accepted = false, within_bounds = false, relocalised = false, drive_reference = false;
    registration::OdometryBounds drift{0, 0, 0, 0}, plausible{0, 0, 0, 0};
  };
  // The last scan made on the way that was accepted, in the model's frame, and its drift.
  struct DriveReference {
    Cloud cloud;
    registration::OdometryBounds drift;
  };
  std::optional<DriveReference> last_drive_;
  // `scan` (odometry frame) registered from `guess` after `driven_m` metres since the anchor;
  // `fit`: how far off its kind of fit may be (ReconstructionConfig::stop_fit_bounds,
  // drive_fit_bounds).
  // `retry_weak`: a fit accepted on fewer than weak_fit_pairs is tried again with the last
  // scan on the way (stops; on the way, the motion-distorted reference pulled the office's first
  // hop 0.4 deg off).
  Registered register_scan(const Cloud& scan, const Eigen::Isometry3d& guess, double driven_m,
                           const registration::OdometryBounds& fit, bool retry_weak);
  // One attempt: `in_guess` (the scan at `guess`) against `reference`, the clouds whose drifts
  // are `drifts`.
  Registered register_against(const Cloud& reference,
                              const std::vector<registration::OdometryBounds>& drifts,
                              const Cloud& in_guess, const Eigen::Isometry3d& guess,
                              double driven_m, const registration::OdometryBounds& fit) const;
  // The odometry's polyline through `scan`'s track (its origin without one), extending
  // odometry_path_m_.
  void follow_odometry(const Cloud& scan);
  // The guess for an odometry pose: chained from the last accepted registration (the anchor).
  Eigen::Isometry3d guess(const Eigen::Isometry3d& odom) const {
    return anchor_pose_ * anchor_odometry_.inverse() * odom;
  }

  std::vector<bool> reference_;  // the first scan and the registered ones: registered against
  std::vector<registration::OdometryBounds> drift_;        // per scan (ReconstructionStep::drift)
  registration::OdometryBounds anchor_drift_{0, 0, 0, 0};  // the anchor's
  double unregistered_m_ = 0.0;  // driven between the last registered scan and the previous one
  // The last accepted registration (a stop's scan or one made while driving) and its odometry.
  Eigen::Isometry3d anchor_pose_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d anchor_odometry_ = Eigen::Isometry3d::Identity();
  double odometry_path_m_ = 0.0;  // the odometry's path since the anchor, from the scans' tracks
  std::optional<Eigen::Vector3d> last_odometry_;  // the last odometry position seen
  bool anchored_while_driving_ = false;           // localise() accepted one on this path
  std::vector<Eigen::Vector2d> visited_;
  // The path planned at the last step, driven since: the waypoints passed before each replan(),
  // where the robot stopped, and the path it drives now, from driving_[leg_start_].
  std::vector<Eigen::Vector2d> driving_;
  std::size_t leg_start_ = 0;
  Eigen::Vector2d leg_end_{0, 0};     // the step's goal: its target, or its leg's end if cut
  Eigen::Vector2d leg_target_{0, 0};  // the position it was planned to (abandon_leg() rejects it)
  std::vector<Eigen::Vector2d> arrived_by_;  // the track to the last scan's position
};

// The odometry's error bounds after driving a path of `driven_m` metres: `base` plus `per_m` per
// metre.
registration::OdometryBounds grown_bounds(const registration::OdometryBounds& base,
                                          const registration::OdometryBounds& per_m,
                                          double driven_m);

// The anchor's drift relative to the references' drifts: per component, the largest difference
// (returned to scans fitted long before, the drift since).
registration::OdometryBounds relative_drift(
    const registration::OdometryBounds& anchor_drift,
    const std::vector<registration::OdometryBounds>& reference_drifts);

// The bounds within which a registration is accepted: relative_drift() grown by `per_m` over the
// `driven_m` metres since the anchor, plus `margin`.
registration::OdometryBounds plausible_bounds(
    const registration::OdometryBounds& anchor_drift,
    const std::vector<registration::OdometryBounds>& reference_drifts,
    const registration::OdometryBounds& per_m, double driven_m,
    const registration::OdometryBounds& margin);

// Whether a registration that moved the odometry's `guess` to `found` stays within `coarse` and
// `fine` together (a search's bounds and the slack of a pass after it): horizontally,
// vertically, in heading and in tilt (the angle between the up axes).
bool allowed_by(const registration::OdometryBounds& coarse,
                const registration::OdometryBounds& fine, const Eigen::Isometry3d& guess,
                const Eigen::Isometry3d& found);

// The first `max_m` metres of a polyline (all of it when shorter, or max_m <= 0).
std::vector<Eigen::Vector2d> truncated(const std::vector<Eigen::Vector2d>& path, double max_m);

// The cloud moved rigidly by `t` (world points, origin and track; sensor points unchanged).
Cloud transformed(const Cloud& cloud, const Eigen::Isometry3d& t);

}  // namespace yawscan::core::reconstruct
