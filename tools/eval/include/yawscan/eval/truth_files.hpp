// The simulator's ground truth (OUT/ground_truth/, docs/worlds.md "Ground truth") read back for
// scoring: world_mesh.ply (the static surfaces), trajectory.csv (the true base pose at 100 Hz, by
// CLOCK_MONOTONIC time) and people.csv (where every person was, by simulated time).
#pragma once

#include <Eigen/Geometry>

#include <chrono>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/error.hpp"
#include "yawscan/core/time.hpp"
#include "yawscan/eval/surface_distance.hpp"

namespace yawscan::eval {

// Simulated time: seconds since the simulation started (trajectory.csv's and people.csv's t_s).
using SimTime = std::chrono::duration<double>;

// A truth file's text; nullopt when it does not exist (for the optional ones), an error when it
// cannot be read.
core::Expected<std::optional<std::string>> read_optional(const std::string& path);

// world_mesh.ply: triangles (polygons are split into fans) with their material and object ids.
struct TruthMesh {
  std::vector<Triangle> triangles;
  std::vector<int> material;                // per triangle (0 when the file has no `material`)
  std::vector<std::uint32_t> object;        // per triangle (0 when the file has no `object`)
  std::vector<std::string> material_names;  // from `comment material K NAME`, by index
};

// Parses the ASCII PLY layout world::world_mesh_ply writes (any element counts; extra scalar
// properties are skipped). Refusals are kParse "NAME:LINE: reason". Memory stays bounded by
// the text's size whatever counts the header declares.
core::Expected<TruthMesh> parse_world_mesh_ply(std::string_view text,
                                               const std::string& name_for_errors);

struct TrajectorySample {
  core::MonoTime time{};   // mono_s
  SimTime t{};             // t_s
  core::StampedPose base;  // base_x_m .. base_yaw_rad, R = Rz(yaw) Ry(pitch) Rx(roll)
  // x_m, y_m, z_m: the scanner's (the scanDrive's, its mounts and angle applied); NaN when the
  // file has no such columns.
  Eigen::Vector3d scanner = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

// trajectory.csv: the true base pose over the run, by CLOCK_MONOTONIC time.
class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(std::vector<TrajectorySample> samples);  // strictly increasing times

  bool empty() const { return samples_.empty(); }
  const std::vector<TrajectorySample>& samples() const { return samples_; }

  // The base pose at `t`: translation linear, rotation SLERP between the neighbouring samples;
  // nullopt outside [first, last] sample time.
  std::optional<core::StampedPose> base_pose_at(core::MonoTime t) const;

  // Simulated time at a CLOCK_MONOTONIC time: t - mean(mono_s - t_s) (one clock, two origins);
  // nullopt without samples.
  std::optional<SimTime> sim_time_at(core::MonoTime t) const;

 private:
  std::vector<TrajectorySample> samples_;
  double mono_minus_sim_s_ = 0.0;
};

// Needs the columns t_s, mono_s, base_x_m, base_y_m, base_z_m, base_roll_rad, base_pitch_rad and
// base_yaw_rad (any order, other columns are skipped); mono_s strictly increasing. Refusals are
// kParse "NAME:LINE: reason". A header without rows is an empty trajectory.
core::Expected<Trajectory> parse_trajectory_csv(std::string_view text,
                                                const std::string& name_for_errors);

// people.csv: every person's footprint centre over the run, by simulated time.
class People {
 public:
  struct Sample {
    double t_s = 0.0;
    Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  };

  People() = default;
  explicit People(std::vector<std::vector<Sample>> tracks);  // per person, t_s increasing

  std::size_t size() const { return tracks_.size(); }  // persons 0 .. size()-1
  bool empty() const { return tracks_.empty(); }
  const std::vector<Sample>& track(std::size_t person) const { return tracks_.at(person); }

  // Linear interpolation between samples, held at the first / last sample outside them;
  // nullopt for a person without samples.
  std::optional<Eigen::Vector2d> position_at(std::size_t person, SimTime t) const;

 private:
  std::vector<std::vector<Sample>> tracks_;
};

// Needs the columns t_s, person, x_m, y_m; per person t_s strictly increasing. Refusals are
// kParse "NAME:LINE: reason".
core::Expected<People> parse_people_csv(std::string_view text, const std::string& name_for_errors);

struct GroundTruth {
  TruthMesh mesh;
  Trajectory trajectory;  // empty when DIR has no trajectory.csv
  People people;          // empty when DIR has no people.csv
};

// Reads DIR/world_mesh.ply (required), DIR/trajectory.csv and DIR/people.csv (optional: absent
// files leave them empty; unreadable or malformed ones are errors).
core::Expected<GroundTruth> load_ground_truth(const std::string& dir);

}  // namespace yawscan::eval
