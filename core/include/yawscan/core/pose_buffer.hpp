// The base's recent poses, to answer "where was the robot at time t" for every beam: linear
// interpolation of the translation and SLERP of the rotation between the two poses around t; past
// the newest pose a constant-velocity extrapolation up to `max_extrapolation`, and beyond that
// (or before the oldest pose) no pose but the gap. Fixed storage (a ring); no allocation after
// construction.
#pragma once

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/time.hpp"
#include "yawscan/core/timed_ring.hpp"

namespace yawscan::core {

struct PoseBufferConfig {
  std::size_t capacity = 1024;          // poses kept (10 s of 100 Hz odometry)
  Nanos max_extrapolation{50'000'000};  // how far past the newest pose it may extrapolate
};

enum class PoseLookup {
  kInterpolated,  // between two poses (or exactly on one)
  kExtrapolated,  // past the newest, within max_extrapolation
  kTooOld,        // before the oldest pose kept
  kTooNew,        // past the newest by more than max_extrapolation
  kEmpty,         // no pose yet
};

struct PoseAt {
  StampedPose pose;  // valid for kInterpolated and kExtrapolated
  PoseLookup status = PoseLookup::kEmpty;
  Nanos gap{0};  // kTooOld: oldest - t; kTooNew / kExtrapolated: t - newest
  bool ok() const {
    return status == PoseLookup::kInterpolated || status == PoseLookup::kExtrapolated;
  }
};

class PoseBuffer {
 public:
  explicit PoseBuffer(PoseBufferConfig config = {});

  // Appends a pose; one not newer than the newest is refused (false).
  bool add(const StampedPose& pose) { return ring_.add(pose); }
  PoseAt at(MonoTime t) const;
  void clear() { ring_.clear(); }

  std::size_t size() const { return ring_.size(); }
  bool empty() const { return ring_.empty(); }
  MonoTime oldest() const { return ring_.oldest().time; }  // oldest() and newest(): not empty()
  MonoTime newest() const { return ring_.newest().time; }
  const PoseBufferConfig& config() const { return config_; }

 private:
  PoseBufferConfig config_;
  TimedRing<StampedPose> ring_;
};

// a + f (b - a): translation linearly, rotation by SLERP (f outside 0..1 extrapolates).
StampedPose interpolate(const StampedPose& a, const StampedPose& b, MonoTime t);

}  // namespace yawscan::core
