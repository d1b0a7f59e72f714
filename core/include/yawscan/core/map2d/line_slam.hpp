// Line-feature EKF SLAM (paper 001 §III): SPmodel line features (a frame on each line, binding
// B = [0 1 0; 0 0 1]), the wheel-space process model, a validation gate on the infinite line plus
// maximal overlap data association, and an iterative EKF that integrates the most certain
// pairing first and re-associates the rest after each integration (docs/map2d.md "EKF SLAM").
// Pure: poses, segments and times come in as arguments.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "yawscan/core/map2d/odometry_model.hpp"
#include "yawscan/core/map2d/types.hpp"
#include "yawscan/core/time.hpp"

namespace yawscan::core::map2d {

struct LineSlamConfig {
  OdometryNoise odometry;
  double gate_chi2 = 9.21;  // validation gate on the infinite line (2 dof; alpha = 0.01)
  int iekf_iterations = 3;  // linearisations per integrated pairing (1: plain EKF)
  // The endpoints' constant, uncorrelated 1D uncertainty along their line. Not in the state and
  // not used by the filter (endpoints only extend); documented for the map's consumers.
  double endpoint_sigma_m = 0.1;
  // An unmatched observation becomes a feature only when it is at least this long and has at
  // least this many supporting points; otherwise it is rejected.
  double min_new_length_m = 0.5;
  int min_new_points = 10;
  double min_overlap_m = 0.0;  // a candidate's overlap with the observation must exceed this
  // A looser gate (2 dof; alpha = 1e-6). An unmatched observation that overlaps a feature within
  // it is that feature seen badly (the gate turns away 1 % of good pairings): it is rejected as
  // ambiguous, not added, since a feature made from the gate's tail would duplicate the wall
  // with an error its covariance does not admit, and pull the robot with it. And when nothing of
  // a scan passes the gate, the most certain pairing within this one is integrated first (the
  // robot is off by more than its covariance admits; the rest then follow). Set it to gate_chi2
  // to turn both off (docs/map2d.md "EKF SLAM").
  double ambiguity_chi2 = 27.6;
  // An ambiguous observation longer than the feature it falls on, when that feature was seen
  // once only (never matched), replaces it: the single sighting gave the robot no information
  // (it is removed exactly), and a short glimpse from afar, a few centimetres off, would
  // otherwise turn every later, better view of its wall away as ambiguous.
  bool replace_single_sightings = true;
  // A line is a wall's face, seen from one side: with the robot on the other side of a
  // feature's line than when the feature was made, an observation is not that feature. The two
  // faces of a partition lie 10-20 cm apart, well inside each other's gate while the map is young;
  // taken for one they pull the robot by the wall's thickness or reject each other as ambiguous.
  // false: any side (the paper's; the default for 2D logs, where a hard side test on a poor pose
  // estimate turned good pairings away: docs/map2d.md "EKF SLAM"). The daemon's
  // map2d.faces_have_sides turns it on for virtual scans.
  bool faces_have_sides = false;
  // Each observed segment's angle is no better than this (1 sigma, added to its alpha variance:
  // a turn about the robot): a virtual scan's lines are taken over the seconds of a 3D scan,
  // whose heading drift (the gyro's bias) turns each segment as a whole, whatever its points'
  // number. 0 (the paper's, and right for a 2D scanner's instantaneous scans): none.
  double segment_heading_sigma_rad = 0.0;
};

// An extracted segment as an SPmodel feature in the robot frame: the frame's x axis runs along
// the line (heading alpha + π/2), its origin at the segment's middle; cov is the (d_y, d_yaw)
// covariance at that frame, converted from the segment's (alpha, r) covariance. s0 <= s1 are the
// endpoints on the frame's x axis. A segment with non-finite values is not valid.
struct ObservedLine {
  Pose2 frame;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  double s0 = 0.0, s1 = 0.0;
  int points = 0;
  bool object = false;  // most of its points are on objects (LineSegment::object_points)
  bool valid = false;
  double length() const { return s1 - s0; }
};
// `heading_sigma_rad`: see LineSlamConfig::segment_heading_sigma_rad.
ObservedLine observed_line(const LineSegment& segment, double heading_sigma_rad = 0.0);
// The same line with its frame turned by π (the lines' direction ambiguity).
ObservedLine flipped(const ObservedLine& line);

// The pairing of a map feature (frame in the world) with an observed line (frame in the robot
// frame) seen from the robot at `robot`: h = B · (the feature's frame relative to the observed
// frame), zero when both are the same line, and its Jacobians with respect to the robot's error
// (robot frame), the feature's (d_y, d_yaw) and the observation's (d_y, d_yaw).
struct LinePairing {
  Eigen::Vector2d h = Eigen::Vector2d::Zero();
  Eigen::Matrix<double, 2, 3> robot = Eigen::Matrix<double, 2, 3>::Zero();
  Eigen::Matrix2d feature = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d observation = Eigen::Matrix2d::Zero();
};
LinePairing line_pairing(const Pose2& robot, const Pose2& feature, const Pose2& observed);

// A new feature robot ⊕ observed: its (d_y, d_yaw) = new_feature_jacobian(observed) · (robot's
// error) + the observation's (d_y, d_yaw).
Eigen::Matrix<double, 2, 3> new_feature_jacobian(const Pose2& observed);

// The SLAM. Internally the map has its own frame, the anchor: the robot's pose at the first
// observe() that finds the map empty. The filter's state (robot, features) lives in that frame,
// where the robot starts certain; the anchor's own uncertainty with respect to the odometry
// frame (the dead reckoning before it) is kept apart, since no observation depends on it, and
// is composed in only where results are given in the world (odometry) frame. This is the exact
// factorisation of the posterior, and it keeps the filter consistent when the first scan comes
// after the robot has moved: otherwise every feature inherits the start's heading error, and the
// second-order effect of that shared error is of the size of the precise relative observations,
// which the EKF then takes for information (docs/map2d.md "Consistency").
class LineSlam {
 public:
  explicit LineSlam(LineSlamConfig config = {});

  // The robot's odometry pose, high-rate (every line / every odometry sample), in time order. The
  // first call sets the start: the SLAM's world frame is the odometry frame and the first pose is
  // certain (zero covariance). Non-finite poses are ignored. `tilt`: the base's tilt at the pose
  // (core::map2d::tilt; not finite when unknown: nothing counted, and the first finite one is
  // the reference), whose changes raise the process noise on steps
  // (OdometryNoise::k_tilt_m2_per_rad).
  void predict_to(const Pose2& odometry, const Eigen::Vector2d& tilt = Eigen::Vector2d::Constant(
                                             std::numeric_limits<double>::quiet_NaN()));

  struct StepReport {
    int observed = 0;   // segments given
    int matched = 0;    // integrated into an existing feature
    int added = 0;      // became a new feature
    int rejected = 0;   // unmatched and too short / too few points / ambiguous (or not valid)
    int ambiguous = 0;  // of those rejected: overlapping a feature just outside the gate
    int replaced = 0;   // features seen once removed for a longer, ambiguous sighting (added)
    double nis = 0.0;   // sum of the integrated pairings' normalised innovations (2 dof each)
  };
  // What became of each segment of the last observe(), in the segments' order.
  enum class Outcome : std::uint8_t { kMatched, kAdded, kRejected, kAmbiguous };
  struct Assignment {
    Outcome outcome = Outcome::kRejected;
    std::uint32_t feature_id = 0;  // matched, added or ambiguous: the feature's id
    double overlap_m = 0.0;        // matched or ambiguous: the overlap with the feature
    double mahalanobis2 = 0.0;     // matched or ambiguous: the distance (before integration)
  };

  // One (virtual) scan's segments in the robot frame at the last predicted pose; the segments'
  // cov is that of (alpha, r). Without a predict_to() before, the start is the origin.
  StepReport observe(std::uint64_t scan, MonoTime time, std::span<const LineSegment> segments);

  // In the world (odometry) frame: features (frame, s0/s1, marginal 2x2 cov including the
  // anchor's uncertainty), the path (one PathPose per observe()) and counts.
  const LineMap& map() const { return map_; }
  std::span<const Assignment> last_assignments() const { return assignments_; }

  Pose2 pose() const { return anchor_ * robot_; }  // the current estimate (predicted since observe)
  Eigen::Matrix3d pose_cov() const;  // cov of its robot-frame perturbation (dx, dy, dyaw)

  // The map frame: the anchor in the world and the cov of its frame's perturbation.
  const Pose2& anchor() const { return anchor_; }
  const Eigen::Matrix3d& anchor_cov() const { return anchor_cov_; }
  // The filter's state covariance, in the map frame: the robot's 3 rows (robot-frame
  // perturbation), then (d_y, d_yaw) per feature in map order.
  Eigen::MatrixXd covariance() const;
  const LineSlamConfig& config() const { return config_; }

 private:
  struct Candidate {
    int feature = -1;
    double overlap = 0.0;
    double d2 = 0.0;
    double det_s = 0.0;
    bool flip = false;
  };
  // A feature's frame in the map frame with its heading's cosine and sine, kept along (the
  // association predicts every feature on every round; trigonometry would dominate).
  struct Frame {
    Pose2 pose;
    double c = 1.0, s = 0.0;
    double side = 1.0;  // the sign of the robot's y in the frame when the feature was made
  };
  // Where the association sees a feature: its frame in the robot frame (heading as c, s).
  struct Predicted {
    double x = 0.0, y = 0.0, c = 1.0, s = 0.0;
  };
  void apply_prediction();
  void reanchor();
  void predict_features();
  // The best candidate for observation `obs` within `gate_chi2`, the features in `skip` left out.
  Candidate associate(std::size_t obs, double gate_chi2, std::span<const int> skip = {}) const;
  void integrate(const ObservedLine& obs, const Candidate& c);
  void extend(std::size_t feature, const ObservedLine& obs);
  void add_feature(const ObservedLine& obs);
  bool can_add(const ObservedLine& obs) const;  // long enough and well supported
  void remove_feature(std::size_t k);
  void reserve_state(Eigen::Index dim);
  void publish();
  // Blocks of the symmetric P, of which only the lower triangle is kept.
  Eigen::Matrix3d p_robot() const;
  Eigen::Matrix<double, 3, 2> p_cross(Eigen::Index i) const;  // robot rows, feature i columns
  Eigen::Matrix2d p_feature(Eigen::Index i) const;

  LineSlamConfig config_;
  bool started_ = false;
  Pose2 odometry_;                                      // the last odometry pose given
  Eigen::Vector2d tilt_ref_ = Eigen::Vector2d::Zero();  // the tilt last counted (hysteresis)
  bool tilt_known_ = false;                             // tilt_ref_ is a measured tilt
  Pose2 anchor_;                                        // the map frame in the world
  Eigen::Matrix3d anchor_cov_ = Eigen::Matrix3d::Zero();
  Pose2 robot_;                  // the current estimate, in the map frame
  OdometryAccumulator pending_;  // motion since the covariance was last predicted
  // capacity x capacity; the lower triangle of its top-left dim_ x dim_ is the state's
  // covariance (the upper is not kept: every update would otherwise touch twice the memory).
  Eigen::MatrixXd p_;
  Eigen::Index dim_ = 3;
  std::vector<Frame> frames_;  // the features in the map frame (map_ has them in the world)
  std::uint32_t next_id_ = 0;
  LineMap map_;
  // Scratch, reused from scan to scan.
  std::vector<Predicted> predicted_;
  std::vector<ObservedLine> obs_;
  std::vector<Eigen::Vector2d> obs_dir_;  // cos, sin of each observed frame's heading
  std::vector<char> pending_obs_;
  std::vector<Assignment> assignments_;
  std::vector<int> replaced_;            // features to remove this scan
  static constexpr char kReplacing = 2;  // pending_obs_: added in place of a feature seen once
  Eigen::VectorXd delta_;
  Eigen::MatrixXd w_;  // capacity x 2
};

// The map as published: the walls, i.e. the features observed at least `min_observations` times,
// most of them not as objects. A segment seen in one virtual scan only is as likely a person, a
// door being opened or a glance past an edge as a wall; it stays in the filter, where a second
// observation confirms it. A feature seen mostly as an object standing free (a machine: its
// surface ends low, ScanPoint2::object) is a landmark, not a wall. The path and the counts are
// kept whole.
LineMap confirmed_features(const LineMap& map, int min_observations);
// Features kept from the published map as objects (observed often enough, mostly as objects).
std::size_t object_features(const LineMap& map, int min_observations);

}  // namespace yawscan::core::map2d
