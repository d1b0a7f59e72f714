// WorldScene (see header).
#include "yawscan/sim/world_scene.hpp"

#include <cmath>
#include <numbers>

namespace yawscan::sim {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
core::MonoTime mono_from_seconds(double s) {
  return core::mono_from_ns(static_cast<std::int64_t>(std::llround(s * 1e9)));
}
}  // namespace

std::optional<Eigen::Isometry3d> ScannerTruth::lms_pose(core::MonoTime t) const {
  const auto base = base_pose ? base_pose(t) : std::optional<Eigen::Isometry3d>();
  const auto drive = drive_deg ? drive_deg(t) : std::optional<double>();
  if (!base || !drive) return std::nullopt;
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  turn.linear() = Eigen::AngleAxisd(*drive * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d lms = Eigen::Isometry3d::Identity();
  lms.translation() = mount.lms_in_drive;
  return *base * mount.drive_in_base * turn * lms;
}

WorldScene::WorldScene(const world::RayCaster& caster, world::BeamModel model,
                       const ScannerTruth& truth)
    : caster_(caster), model_(std::move(model)), truth_(truth) {}

std::optional<double> WorldScene::range(double time_s, double angle_deg, double max_range_m) const {
  const auto e = echo(time_s, angle_deg, max_range_m);
  return e ? std::optional<double>(e->range_m) : std::nullopt;
}

std::optional<LmsEcho> WorldScene::echo(double time_s, double angle_deg, double max_range_m) const {
  const core::MonoTime t = mono_from_seconds(time_s);
  const auto base = truth_.base_pose ? truth_.base_pose(t) : std::nullopt;
  const auto drive = truth_.drive_deg ? truth_.drive_deg(t) : std::nullopt;
  if (!base || !drive) {
    unknown_pose_.fetch_add(1, std::memory_order_relaxed);
    return std::nullopt;
  }
  const core::BeamRay ray = core::beam_in_base(truth_.mount, *drive * kDeg, angle_deg * kDeg);
  const Eigen::Vector3d origin = *base * ray.origin;
  const Eigen::Vector3d direction = base->linear() * ray.direction;
  rays_.fetch_add(1, std::memory_order_relaxed);
  const auto r = model_.measure(caster_, origin, direction, core::to_seconds(t - truth_.epoch));
  if (!r) return std::nullopt;
  const double measured = r->range_m + truth_.mount.range_bias_m;  // the unit's systematic error
  if (measured > max_range_m) return std::nullopt;
  return LmsEcho{measured, r->intensity};
}

}  // namespace yawscan::sim
