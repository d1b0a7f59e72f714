// What the simulated LMS 291 sees in a world: each beam ray cast from the scanner's true pose at
// that beam's own time — the base's pose then, the drive's angle then, the mount — through the
// beam model (noise, mixed pixels, intensity). The LmsDevice asks beam by beam (LmsScene).
#pragma once

#include <atomic>
#include <functional>
#include <optional>

#include <Eigen/Geometry>

#include "yawscan/core/scanner_geometry.hpp"
#include "yawscan/core/time.hpp"
#include "yawscan/sim/lms_scene.hpp"
#include "yawscan/sim/world/beam_model.hpp"
#include "yawscan/sim/world/ray_caster.hpp"

namespace yawscan::sim {

// The scanner's true pose, from the base's and the drive's histories.
struct ScannerTruth {
  std::function<std::optional<Eigen::Isometry3d>(core::MonoTime)> base_pose;  // base in world
  std::function<std::optional<double>(core::MonoTime)> drive_deg;             // unwrapped
  core::ScannerMount mount;
  core::MonoTime epoch{};  // simulated time 0 (people start walking from here)

  // The LMS's frame in the world at `t` (x: beam 90 deg at drive 0, as beam_in_base), if known.
  std::optional<Eigen::Isometry3d> lms_pose(core::MonoTime t) const;
};

class WorldScene : public LmsScene {
 public:
  // `truth` is kept by reference: its owner sets the epoch when the run starts.
  WorldScene(const world::RayCaster& caster, world::BeamModel model, const ScannerTruth& truth);

  std::optional<double> range(double time_s, double angle_deg, double max_range_m) const override;
  std::optional<LmsEcho> echo(double time_s, double angle_deg, double max_range_m) const override;

  // Counted on the LMS's thread, read by any (monitoring only).
  std::uint64_t rays() const { return rays_.load(std::memory_order_relaxed); }
  std::uint64_t unknown_pose() const { return unknown_pose_.load(std::memory_order_relaxed); }

 private:
  const world::RayCaster& caster_;
  mutable world::BeamModel model_;  // its noise generator advances with each beam (pty thread)
  const ScannerTruth& truth_;
  mutable std::atomic<std::uint64_t> rays_{0};
  mutable std::atomic<std::uint64_t> unknown_pose_{0};
};

}  // namespace yawscan::sim
