// The LMS 291 beam on top of the ray caster: Gaussian range noise, no return past the range or
// from too dark a surface, intensity from reflectivity, incidence and range, and mixed pixels at
// edges from rays across the beam's footprint. Seeded: the same seed and calls give the same
// returns. Quantisation to the telegram's unit is the LMS device encoding's job, not this one's.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <random>

#include "yawscan/sim/world/ray_caster.hpp"

namespace yawscan::sim::world {

struct BeamModelConfig {
  double range_sigma_m = 0.010;  // Gaussian range noise (LMS 291: ~10 mm)
  double max_range_m = 80.0;     // nothing returns from further away
  // A surface returns when reflectivity x cos(incidence) >= min_reflectivity x
  // max(1, (range / dark_reference_range_m)^2): 2 % up to 13.4 m, 10 % at 30 m (the LMS 291
  // datasheet's figure), 71 % at 80 m.
  double min_reflectivity = 0.02;
  double dark_reference_range_m = 13.4;
  bool mixed_pixels = true;
  double beam_divergence_rad = 0.0044;  // full angle of the footprint (LMS 291: ~0.25 deg)
  // Across the footprint two more rays are cast at +-divergence/2; when the ranges they and the
  // centre ray hit spread over more than mixed_min_separation_m, the beam returns with
  // probability mixed_probability a range between the nearest and the furthest of them
  // (uniformly: the unknown share of the footprint on each surface), otherwise the centre's.
  double mixed_min_separation_m = 0.10;
  double mixed_probability = 0.5;
};

struct BeamReturn {
  double range_m = 0.0;  // with noise, metres
  // reflectivity x cos(incidence) x min(1, (dark_reference_range_m / range)^2), 0..1: the
  // echo's strength relative to a white surface met head-on at close range.
  double intensity = 0.0;
  bool mixed = false;        // a mixed pixel: a range between two surfaces
  std::uint32_t object = 0;  // what the centre ray hit (object_id, mesh.hpp)
  bool dynamic = false;      // the centre ray hit a person
};

class BeamModel {
 public:
  BeamModel(BeamModelConfig config, std::uint32_t seed);

  // One beam from `origin` along `unit_direction` at simulated time `time_s`. The footprint's
  // extra rays go along the horizontal perpendicular of the beam (the x axis for a vertical
  // beam): edges of doors, pillars and people.
  std::optional<BeamReturn> measure(const RayCaster& caster, const Eigen::Vector3d& origin,
                                    const Eigen::Vector3d& unit_direction, double time_s);
  // The same with the footprint's rays along `across` (unit, perpendicular to the beam), e.g.
  // towards the neighbouring beam of the fan.
  std::optional<BeamReturn> measure(const RayCaster& caster, const Eigen::Vector3d& origin,
                                    const Eigen::Vector3d& unit_direction, double time_s,
                                    const Eigen::Vector3d& across);

  const BeamModelConfig& config() const { return config_; }

 private:
  double uniform();   // [0, 1), the same on every standard library
  double gaussian();  // N(0, 1) by Box-Muller

  BeamModelConfig config_;
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace yawscan::sim::world
