// AngleHistory (see header).
#include "yawscan/core/angle_history.hpp"

namespace yawscan::core {

std::optional<double> AngleHistory::angle_at(MonoTime t) const {
  const std::size_t n = ring_.size();
  if (n == 0 || t < ring_.oldest().time || t > ring_.newest().time) return std::nullopt;
  if (t == ring_.newest().time) return ring_.newest().angle_rad;
  const std::size_t i = ring_.bracket(t);
  const AngleSample& a = ring_.get(i);
  const AngleSample& b = ring_.get(i + 1);
  const double f =
      static_cast<double>((t - a.time).count()) / static_cast<double>((b.time - a.time).count());
  return a.angle_rad + f * (b.angle_rad - a.angle_rad);
}

}  // namespace yawscan::core
