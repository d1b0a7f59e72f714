// Cloud (see header).
#include "yawscan/core/cloud.hpp"

namespace yawscan::core {

namespace {
template <class... V>
void reserve_all(std::size_t n, V&... v) {
  (v.reserve(n), ...);
}
template <class... V>
void clear_all(V&... v) {
  (v.clear(), ...);
}
}  // namespace

void Cloud::reserve(std::size_t points, std::size_t lines) {
  reserve_all(points, x, y, z, sx, sy, sz, range_m, theta_rad, phi_rad, intensity, time_ns, line,
              beam);
  track.reserve(lines);
  capacity_ = points;
  track_capacity_ = lines;
}

void Cloud::clear() {
  clear_all(x, y, z, sx, sy, sz, range_m, theta_rad, phi_rad, intensity, time_ns, line, beam,
            track);
  index = 0;
  origin = StampedPose{};
  start = end = MonoTime{};
  dropped = 0;
}

bool Cloud::push(const CloudPoint& p) {
  if (capacity_ != 0 && x.size() >= capacity_) {
    ++dropped;
    return false;
  }
  x.push_back(p.world.x());
  y.push_back(p.world.y());
  z.push_back(p.world.z());
  sx.push_back(p.sensor.x());
  sy.push_back(p.sensor.y());
  sz.push_back(p.sensor.z());
  range_m.push_back(p.range_m);
  theta_rad.push_back(p.theta_rad);
  phi_rad.push_back(p.phi_rad);
  intensity.push_back(p.intensity);
  time_ns.push_back(to_ns(p.time));
  line.push_back(p.line);
  beam.push_back(p.beam);
  if (x.size() == 1) start = p.time;
  end = p.time;
  return true;
}

bool Cloud::push_track(const StampedPose& pose) {
  if (track_capacity_ != 0 && track.size() >= track_capacity_) return false;
  track.push_back(pose);
  return true;
}

CloudPoint Cloud::point(std::size_t i) const {
  CloudPoint p;
  p.world = {x[i], y[i], z[i]};
  p.sensor = {sx[i], sy[i], sz[i]};
  p.range_m = range_m[i];
  p.theta_rad = theta_rad[i];
  p.phi_rad = phi_rad[i];
  p.intensity = intensity[i];
  p.time = mono_from_ns(time_ns[i]);
  p.line = line[i];
  p.beam = beam[i];
  return p;
}

}  // namespace yawscan::core
