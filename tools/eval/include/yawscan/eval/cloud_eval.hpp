// How well a 3D cloud fits the simulator's true surfaces, for the cloud as the daemon made it and
// as it would look without move compensation (uncompensated) or with the gyro's rotation only
// (rotation-only): distance statistics per variant, people and near-zero ranges left out.
//
// Anchoring (CloudEvalConfig::anchor, default on): the daemon's clouds are in its odometry frame,
// and how far dead reckoning had drifted before the scan began is not what move compensation is
// about. So every variant is first mapped by A = T_true(origin.time) * origin^-1, where origin is
// the cloud's start pose (odometry) and T_true the true base pose then (trajectory.csv): the scan
// starts at the true pose, and what remains is the motion during the scan and its compensation.
// Without anchoring the points are compared as stored (right when odometry is the world frame).
#pragma once

#include <Eigen/Geometry>

#include <array>
#include <span>
#include <string>
#include <vector>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/error.hpp"
#include "yawscan/eval/surface_distance.hpp"
#include "yawscan/eval/truth_files.hpp"

namespace yawscan::eval {

enum class Variant {
  kMade,           // world xyz as stored
  kUncompensated,  // origin * drive_in_base * sensor: one pose for the whole scan
  kRotationOnly,   // [R(t_point), t_origin] * drive_in_base * sensor: gyro compensation only
};
inline constexpr std::array<Variant, 3> kVariants{Variant::kMade, Variant::kUncompensated,
                                                  Variant::kRotationOnly};
const char* variant_name(Variant v);  // "made", "uncompensated", "rotation_only"

// The base rotation along `track` (sorted by time) at `t`: SLERP between the neighbouring poses.
// Beyond the ends (the track has a pose at each line's middle beam, so the first and the last
// half line lie outside it) the first / last segment's turn is continued, for at most one more
// segment's time, then held. Identity for an empty track.
Eigen::Quaterniond track_rotation_at(std::span<const core::StampedPose> track, core::MonoTime t);

// A variant's points in the cloud's own frame (before anchoring), one per cloud point.
// kUnavailable when the cloud lacks what it needs: sensor coordinates (uncompensated and
// rotation-only), the track and point times (rotation-only); kInvalidArgument when its arrays
// differ in length.
core::Expected<std::vector<Eigen::Vector3d>> variant_points(const core::Cloud& cloud, Variant v);

struct CloudEvalConfig {
  bool anchor = true;            // see the top of this file
  double person_radius_m = 0.6;  // points this close (horizontally) to a person are excluded
  double min_range_m = 0.05;     // points with a shorter range are ignored
  double within_m = 0.05;        // DistanceStats::within_fraction counts distances <= this
};

struct DistanceStats {
  std::size_t count = 0;  // distances summarised; the other fields are 0 when it is 0
  double rms_m = 0.0, mean_m = 0.0, median_m = 0.0, p95_m = 0.0, max_m = 0.0;
  double within_fraction = 0.0;  // of the distances <= within_m
};

// Percentiles interpolate linearly between order statistics (the median of 1, 2 is 1.5).
DistanceStats summarize(std::vector<float> distances_m, double within_m);

struct VariantEval {
  bool available = false;
  std::string unavailable_reason;  // why not, when !available
  DistanceStats stats;
  std::vector<float> distances_m;  // one per evaluated point, in point order
};

// How people were left out: not at all (no people in the truth), by where each was at the
// point's time, or (a cloud without point times, e.g. from a 3DTK file) by anywhere anyone went
// during the run.
enum class PeopleBy { kNone, kTime, kPath };
const char* people_by_name(PeopleBy p);  // "none", "time", "path"

struct CloudEval {
  std::size_t points = 0;               // in the cloud
  std::size_t evaluated = 0;            // scored: points - excluded_people - ignored_short_range
  std::size_t excluded_people = 0;      // within person_radius_m of a person
  std::size_t ignored_short_range = 0;  // range below min_range_m (or world xyz not finite)
  PeopleBy people_by = PeopleBy::kNone;
  bool anchored = false;
  Eigen::Isometry3d anchor = Eigen::Isometry3d::Identity();  // A (identity when not anchored)
  // When anchored: how far the odometry was off the truth at the scan's origin.
  double start_offset_m = 0.0;          // |t_true - t_origin|
  double start_turn_rad = 0.0;          // the angle of R_true * R_origin^-1
  std::array<VariantEval, 3> variants;  // indexed by Variant

  const VariantEval& operator[](Variant v) const { return variants[static_cast<std::size_t>(v)]; }
};

// The clouds pooled: counts added, each variant's distances concatenated (over the clouds that
// have it) and summarised again; anchored when every cloud was; people_by the coarsest used.
CloudEval combine(std::span<const CloudEval> clouds, const CloudEvalConfig& config = {});

class CloudEvaluator {
 public:
  // Builds the surface hierarchy from truth.mesh once.
  explicit CloudEvaluator(GroundTruth truth, CloudEvalConfig config = {});

  // Scores one cloud. People are excluded by the made variant's (anchored) position at each
  // point's time (see PeopleBy), and the same points are then scored in every variant. A cloud
  // whose ranges are all 0 (a 3DTK file has none) has no short-range filter. Errors: no
  // surfaces (kInvalidArgument), anchoring or people by time without a trajectory (kNotFound),
  // anchoring a cloud without an origin time or with one outside the trajectory
  // (kInvalidArgument), arrays of different lengths.
  core::Expected<CloudEval> evaluate(const core::Cloud& cloud) const;

  const SurfaceDistance& surfaces() const { return surfaces_; }
  const CloudEvalConfig& config() const { return config_; }

 private:
  CloudEvalConfig config_;
  SurfaceDistance surfaces_;
  Trajectory trajectory_;
  People people_;
};

}  // namespace yawscan::eval
