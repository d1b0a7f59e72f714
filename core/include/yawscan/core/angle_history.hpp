// The scanDrive's recent angle, unwrapped, against host time: each aligned encoder sample kept in
// a fixed ring, the angle at any time between the oldest and newest sample by linear
// interpolation (the drive turns smoothly between 1 kHz samples). No allocation after
// construction.
#pragma once

#include <optional>

#include "yawscan/core/time.hpp"
#include "yawscan/core/timed_ring.hpp"

namespace yawscan::core {

struct AngleSample {
  MonoTime time{};
  double angle_rad = 0.0;  // unwrapped
};

class AngleHistory {
 public:
  explicit AngleHistory(std::size_t capacity = 256) : ring_(capacity) {}

  bool add(MonoTime t, double unwrapped_rad) { return ring_.add({t, unwrapped_rad}); }
  void clear() { ring_.clear(); }
  // The angle at `t`, for oldest <= t <= newest.
  std::optional<double> angle_at(MonoTime t) const;

  std::size_t size() const { return ring_.size(); }
  bool empty() const { return ring_.empty(); }
  const AngleSample& get(std::size_t i) const { return ring_.get(i); }  // 0: oldest
  const AngleSample& newest() const { return ring_.newest(); }
  const AngleSample& oldest() const { return ring_.oldest(); }

 private:
  TimedRing<AngleSample> ring_;
};

}  // namespace yawscan::core
