// The World's two pure queries: the floor height under a point (later floor regions win) and
// where a person is at a simulated time (walking its path at its speed, looping or back and forth).
#include "yawscan/sim/world/world.hpp"

#include <cmath>

namespace yawscan::sim::world {

namespace {

// Even-odd test; points exactly on an edge may fall either way.
bool inside(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  bool in = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
      if (p.x() < x) in = !in;
    }
  }
  return in;
}

// The point `s` metres along the polyline (closed: the last point joins the first).
Eigen::Vector2d point_along(const std::vector<Eigen::Vector2d>& path, bool closed, double s) {
  const std::size_t n = path.size();
  const std::size_t segments = closed ? n : n - 1;
  for (std::size_t k = 0; k < segments; ++k) {
    const Eigen::Vector2d& a = path[k];
    const Eigen::Vector2d& b = path[(k + 1) % n];
    const double length = (b - a).norm();
    if (s <= length) return length > 0.0 ? Eigen::Vector2d(a + (b - a) * (s / length)) : a;
    s -= length;
  }
  return closed ? path.front() : path.back();
}

double path_length(const std::vector<Eigen::Vector2d>& path, bool closed) {
  double length = 0.0;
  const std::size_t n = path.size();
  const std::size_t segments = closed ? n : n - 1;
  for (std::size_t k = 0; k < segments; ++k) length += (path[(k + 1) % n] - path[k]).norm();
  return length;
}

}  // namespace

double World::floor_z(const Eigen::Vector2d& xy) const {
  for (auto it = floors.rbegin(); it != floors.rend(); ++it) {
    if (it->polygon.size() >= 3 && inside(it->polygon, xy)) return it->z_m;
  }
  return 0.0;
}

Eigen::Vector2d World::person_at(std::size_t i, double t_s) const {
  if (i >= people.size()) return Eigen::Vector2d::Zero();
  const Person& p = people[i];
  if (p.path.empty()) return Eigen::Vector2d::Zero();
  if (p.path.size() == 1 || t_s <= p.start_s || p.speed_m_s <= 0.0) return p.path.front();
  const double length = path_length(p.path, p.loop);
  if (!(length > 0.0)) return p.path.front();
  const double walked = (t_s - p.start_s) * p.speed_m_s;
  if (p.loop) return point_along(p.path, true, std::fmod(walked, length));
  double s = std::fmod(walked, 2.0 * length);  // out to the end, then back
  if (s > length) s = 2.0 * length - s;
  return point_along(p.path, false, s);
}

}  // namespace yawscan::sim::world
