// The LMS beam model: detection threshold, intensity, mixed pixels across the footprint and
// Gaussian range noise from a seeded generator with a portable uniform and Box-Muller.
#include "yawscan/sim/world/beam_model.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace yawscan::sim::world {

BeamModel::BeamModel(BeamModelConfig config, std::uint32_t seed)
    : config_(config), rng_(std::uint64_t{seed} * 0x9E3779B97F4A7C15ull + 1) {}

double BeamModel::uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

double BeamModel::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
  has_spare_ = true;
  return r * std::cos(2.0 * std::numbers::pi * u2);
}

std::optional<BeamReturn> BeamModel::measure(const RayCaster& caster, const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& unit_direction, double time_s) {
  Eigen::Vector3d across = unit_direction.cross(Eigen::Vector3d::UnitZ());
  if (across.squaredNorm() < 1e-12) across = Eigen::Vector3d::UnitX();
  return measure(caster, origin, unit_direction, time_s, across.normalized());
}

std::optional<BeamReturn> BeamModel::measure(const RayCaster& caster, const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& unit_direction, double time_s,
                                             const Eigen::Vector3d& across) {
  const double max_range = config_.max_range_m;
  const std::optional<RayHit> centre = caster.cast(origin, unit_direction, max_range, time_s);
  if (!centre) return std::nullopt;
  const double r = centre->range_m;
  const double cos_incidence = std::clamp(-centre->normal.dot(unit_direction), 0.0, 1.0);
  const double echo = centre->reflectivity * cos_incidence;
  const double rel = r / config_.dark_reference_range_m;
  if (echo < config_.min_reflectivity * std::max(1.0, rel * rel)) return std::nullopt;

  BeamReturn out;
  out.range_m = r;
  out.intensity = std::clamp(echo * std::min(1.0, 1.0 / (rel * rel)), 0.0, 1.0);
  out.object = centre->object;
  out.dynamic = centre->dynamic;

  if (config_.mixed_pixels && config_.beam_divergence_rad > 0.0) {
    const double offset = std::tan(0.5 * config_.beam_divergence_rad);
    double near = r;
    double far = r;
    for (const double side : {-1.0, 1.0}) {
      const Eigen::Vector3d d = (unit_direction + side * offset * across).normalized();
      if (const auto h = caster.cast(origin, d, max_range, time_s)) {
        near = std::min(near, h->range_m);
        far = std::max(far, h->range_m);
      }
    }
    if (far - near > config_.mixed_min_separation_m && uniform() < config_.mixed_probability) {
      out.range_m = near + uniform() * (far - near);
      out.mixed = true;
    }
  }
  out.range_m += config_.range_sigma_m * gaussian();
  return out;
}

}  // namespace yawscan::sim::world
