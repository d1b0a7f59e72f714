// What the assembler hands to the stream server through the `assembler.stream` ring: every
// measured point (polar measurement, intensity, time, world position), and markers — a line's end
// (its telegram's reception time: the server sends the line's points then) and a 3D scan's start
// and end with the base pose. One trivially copyable item, so the ring stays SPSC and allocation
// free.
#pragma once

#include <cstdint>

#include "yawscan/core/cloud.hpp"

namespace yawscan::daemon {

struct StreamPoint {
  std::int64_t time_ns = 0;  // CLOCK_MONOTONIC of the beam
  float range_m = 0, theta_rad = 0, phi_rad = 0, intensity = 0;
  float x = 0, y = 0, z = 0;  // world (odometry) frame, move-compensated
  std::uint16_t beam = 0;
};

struct StreamMarker {
  std::int64_t time_ns = 0;      // line end: the line's last beam; scan start/end: the line's time
  std::int64_t received_ns = 0;  // line end: the LMS telegram's last byte
  std::uint32_t scan = 0;        // the 3D scan (its index) the line / marker belongs to
  std::uint32_t line = 0;        // line end: the LMS line's sequence number
  std::uint32_t points = 0;      // line end: points in the line; scan end: points in the scan
  float qw = 1, qx = 0, qy = 0, qz = 0;  // base pose (world <- base) at time_ns
  float tx = 0, ty = 0, tz = 0;
};

struct StreamItem {
  enum class Kind : std::uint8_t { kPoint, kLineEnd, kScanStart, kScanEnd };
  Kind kind = Kind::kPoint;
  union {
    StreamPoint point;
    StreamMarker marker;
  };
  StreamItem() : point() {}
  static StreamItem of(const StreamPoint& p) {
    StreamItem i;
    i.point = p;
    return i;
  }
  static StreamItem of(Kind kind, const StreamMarker& m) {
    StreamItem i;
    i.kind = kind;
    i.marker = m;
    return i;
  }
};

// A marker at `pose` (its time and the base pose) for 3D scan `scan`; the rest zero.
StreamMarker marker_at(const core::StampedPose& pose, std::uint32_t scan);

}  // namespace yawscan::daemon
