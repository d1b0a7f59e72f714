// FixedRoom: ray against three walls and a round pillar (see header).
#include "yawscan/sim/lms_scene.hpp"

#include <cmath>
#include <limits>

namespace yawscan::sim {

std::optional<double> FixedRoom::range(double, double angle_deg, double max_range_m) const {
  const double a = angle_deg * M_PI / 180.0;
  const double dx = std::cos(a);  // angle 0: to the right
  const double dy = std::sin(a);  // angle 90: straight ahead
  double best = std::numeric_limits<double>::infinity();
  auto hit = [&](double t) {
    if (t > 1e-9 && t < best) best = t;
  };
  if (dx > 1e-12) hit(right_m / dx);
  if (dx < -1e-12) hit(-left_m / dx);
  if (dy > 1e-12) hit(front_m / dy);
  // Pillar: |t d - c|^2 = r^2.
  const double b = dx * pillar_x_m + dy * pillar_y_m;
  const double c =
      pillar_x_m * pillar_x_m + pillar_y_m * pillar_y_m - pillar_radius_m * pillar_radius_m;
  const double disc = b * b - c;
  if (disc >= 0) hit(b - std::sqrt(disc));
  if (!std::isfinite(best) || best > max_range_m) return std::nullopt;
  return best;
}

}  // namespace yawscan::sim
