// PoseBuffer (see header).
#include "yawscan/core/pose_buffer.hpp"

#include <cmath>
#include <numbers>

namespace yawscan::core {

StampedPose interpolate(const StampedPose& a, const StampedPose& b, MonoTime t) {
  const double span = static_cast<double>((b.time - a.time).count());
  const double f = span > 0 ? static_cast<double>((t - a.time).count()) / span : 0.0;
  StampedPose p;
  p.time = t;
  p.translation = a.translation + f * (b.translation - a.translation);
  if (f >= 0.0 && f <= 1.0) {
    p.rotation = a.rotation.slerp(f, b.rotation);
  } else {
    // Extrapolation: the relative rotation scaled by f (slerp is only defined on [0, 1]).
    Eigen::AngleAxisd delta(a.rotation.conjugate() * b.rotation);
    if (delta.angle() > std::numbers::pi) delta.angle() -= 2.0 * std::numbers::pi;
    p.rotation =
        a.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(f * delta.angle(), delta.axis()));
  }
  p.rotation.normalize();
  return p;
}

PoseBuffer::PoseBuffer(PoseBufferConfig config) : config_(config), ring_(config.capacity) {}

PoseAt PoseBuffer::at(MonoTime t) const {
  PoseAt out;
  const std::size_t n = ring_.size();
  if (n == 0) return out;
  if (t < oldest()) {
    out.status = PoseLookup::kTooOld;
    out.gap = oldest() - t;
    return out;
  }
  if (t >= newest()) {
    out.gap = t - newest();
    if (out.gap > config_.max_extrapolation) {
      out.status = PoseLookup::kTooNew;
      return out;
    }
    out.status = out.gap == Nanos{0} ? PoseLookup::kInterpolated : PoseLookup::kExtrapolated;
    if (n == 1) {
      out.pose = ring_.newest();
      out.pose.time = t;
    } else {
      out.pose = interpolate(ring_.get(n - 2), ring_.get(n - 1), t);
    }
    return out;
  }
  const std::size_t i = ring_.bracket(t);
  out.pose = interpolate(ring_.get(i), ring_.get(i + 1), t);
  out.status = PoseLookup::kInterpolated;
  return out;
}

}  // namespace yawscan::core
