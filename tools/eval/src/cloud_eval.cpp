// Cloud evaluation (see header): the three variants of a cloud's points, anchoring, people and
// short ranges left out, distances to the true surfaces and their statistics.
#include "yawscan/eval/cloud_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <unordered_map>
#include <utility>

namespace yawscan::eval {

namespace {

using core::ErrorCode;
using Eigen::Vector3d;

std::string seconds_text(core::MonoTime t) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6f s", core::to_seconds(t.time_since_epoch()));
  return buf;
}

double quantile(const std::vector<float>& sorted, double q) {
  const double h = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double f = h - static_cast<double>(lo);
  return static_cast<double>(sorted[lo]) +
         f * (static_cast<double>(sorted[hi]) - static_cast<double>(sorted[lo]));
}

bool has_sensor(const core::Cloud& c) {
  const std::size_t n = c.size();
  if (c.sx.size() != n || c.sy.size() != n || c.sz.size() != n) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if (c.sx[i] != 0.0f || c.sy[i] != 0.0f || c.sz[i] != 0.0f) return true;
  }
  return false;
}

template <class T>
bool any_nonzero(const std::vector<T>& v) {
  return std::any_of(v.begin(), v.end(), [](T x) { return x != T{}; });
}

// Without point times: everywhere people.csv has anyone during the run (samples and the straight
// pieces between them, every quarter radius), in cells of the radius for a 3 x 3 lookup.
class PathFootprint {
 public:
  PathFootprint(const People& people, double radius_m)
      : cell_(std::max(radius_m, 1e-3)), r2_(radius_m * radius_m) {
    for (std::size_t k = 0; k < people.size(); ++k) {
      const std::vector<People::Sample>& s = people.track(k);
      for (std::size_t j = 0; j < s.size(); ++j) {
        add(s[j].xy);
        if (j + 1 == s.size()) break;
        const double len = (s[j + 1].xy - s[j].xy).norm();
        const double pieces = std::min(std::ceil(len / (0.25 * cell_)), 1e4);
        for (double q = 1; q < pieces; ++q) add(s[j].xy + (q / pieces) * (s[j + 1].xy - s[j].xy));
      }
    }
  }

  bool near(const Eigen::Vector2d& p) const {
    const auto c = cell_of(p);
    if (!c) return false;
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(key(c->first + dx, c->second + dy));
        if (it == cells_.end()) continue;
        for (const Eigen::Vector2d& q : it->second) {
          if ((p - q).squaredNorm() < r2_) return true;
        }
      }
    }
    return false;
  }

 private:
  std::optional<std::pair<std::int64_t, std::int64_t>> cell_of(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d c = p / cell_;
    if (!(std::abs(c.x()) < 1e15 && std::abs(c.y()) < 1e15)) return std::nullopt;
    return std::make_pair(static_cast<std::int64_t>(std::floor(c.x())),
                          static_cast<std::int64_t>(std::floor(c.y())));
  }
  static std::uint64_t key(std::int64_t x, std::int64_t y) {
    return (static_cast<std::uint64_t>(x) << 32) ^ static_cast<std::uint64_t>(y);
  }
  void add(const Eigen::Vector2d& p) {
    if (const auto c = cell_of(p)) cells_[key(c->first, c->second)].push_back(p);
  }

  double cell_;
  double r2_;
  std::unordered_map<std::uint64_t, std::vector<Eigen::Vector2d>> cells_;
};

Vector3d sensor_of(const core::Cloud& c, std::size_t i) {
  return {static_cast<double>(c.sx[i]), static_cast<double>(c.sy[i]), static_cast<double>(c.sz[i])};
}

}  // namespace

const char* variant_name(Variant v) {
  switch (v) {
    case Variant::kMade:
      return "made";
    case Variant::kUncompensated:
      return "uncompensated";
    case Variant::kRotationOnly:
      return "rotation_only";
  }
  return "?";
}

const char* people_by_name(PeopleBy p) {
  switch (p) {
    case PeopleBy::kNone:
      return "none";
    case PeopleBy::kTime:
      return "time";
    case PeopleBy::kPath:
      return "path";
  }
  return "?";
}

Eigen::Quaterniond track_rotation_at(std::span<const core::StampedPose> track, core::MonoTime t) {
  if (track.empty()) return Eigen::Quaterniond::Identity();
  if (track.size() == 1) return track.front().rotation;
  // The segment around t, or the first / last one for times beyond the track.
  auto after =
      std::upper_bound(track.begin(), track.end(), t,
                       [](core::MonoTime v, const core::StampedPose& p) { return v < p.time; });
  after = std::clamp(after, track.begin() + 1, track.end() - 1);
  const core::StampedPose& b = *after;
  const core::StampedPose& a = *(after - 1);
  if (!(b.time > a.time)) return b.rotation;
  // In double: times from a file may be far apart (no int64 overflow).
  const auto ns = [](core::MonoTime x) { return static_cast<double>(core::to_ns(x)); };
  const double f = std::clamp((ns(t) - ns(a.time)) / (ns(b.time) - ns(a.time)), -1.0, 2.0);
  return a.rotation.slerp(f, b.rotation).normalized();
}

core::Expected<std::vector<Vector3d>> variant_points(const core::Cloud& cloud, Variant v) {
  const std::size_t n = cloud.size();
  if (cloud.y.size() != n || cloud.z.size() != n) {
    return core::make_error(ErrorCode::kInvalidArgument,
                            "the cloud's x, y and z arrays differ in length");
  }
  std::vector<Vector3d> out;
  if (v == Variant::kMade) {
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      out.emplace_back(static_cast<double>(cloud.x[i]), static_cast<double>(cloud.y[i]),
                       static_cast<double>(cloud.z[i]));
    }
    return out;
  }
  if (!has_sensor(cloud)) {
    return core::make_error(ErrorCode::kUnavailable, "the cloud has no sensor coordinates");
  }
  const Eigen::Isometry3d& mount = cloud.mount.drive_in_base;
  if (v == Variant::kUncompensated) {
    const Eigen::Isometry3d m = cloud.origin.isometry() * mount;
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) out.push_back(m * sensor_of(cloud, i));
    return out;
  }
  if (cloud.track.empty()) {
    return core::make_error(ErrorCode::kUnavailable, "the cloud has no pose track");
  }
  if (cloud.time_ns.size() != n || !any_nonzero(cloud.time_ns)) {
    return core::make_error(ErrorCode::kUnavailable, "the cloud has no point times");
  }
  std::vector<core::StampedPose> track = cloud.track;  // line order; by time to be sure
  std::stable_sort(
      track.begin(), track.end(),
      [](const core::StampedPose& a, const core::StampedPose& b) { return a.time < b.time; });
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Quaterniond r = track_rotation_at(track, core::mono_from_ns(cloud.time_ns[i]));
    out.push_back(r * (mount * sensor_of(cloud, i)) + cloud.origin.translation);
  }
  return out;
}

DistanceStats summarize(std::vector<float> distances_m, double within_m) {
  DistanceStats s;
  s.count = distances_m.size();
  if (distances_m.empty()) return s;
  std::sort(distances_m.begin(), distances_m.end());
  double sum = 0.0, sum2 = 0.0;
  std::size_t within = 0;
  for (float f : distances_m) {
    const auto d = static_cast<double>(f);
    sum += d;
    sum2 += d * d;
    within += d <= within_m ? 1u : 0u;
  }
  const auto n = static_cast<double>(s.count);
  s.rms_m = std::sqrt(sum2 / n);
  s.mean_m = sum / n;
  s.median_m = quantile(distances_m, 0.5);
  s.p95_m = quantile(distances_m, 0.95);
  s.max_m = static_cast<double>(distances_m.back());
  s.within_fraction = static_cast<double>(within) / n;
  return s;
}

CloudEval combine(std::span<const CloudEval> clouds, const CloudEvalConfig& config) {
  CloudEval total;
  total.anchored = !clouds.empty();
  for (const CloudEval& c : clouds) {
    total.points += c.points;
    total.evaluated += c.evaluated;
    total.excluded_people += c.excluded_people;
    total.ignored_short_range += c.ignored_short_range;
    total.anchored = total.anchored && c.anchored;
    total.people_by = std::max(total.people_by, c.people_by);
  }
  for (Variant v : kVariants) {
    VariantEval& t = total.variants[static_cast<std::size_t>(v)];
    std::size_t size = 0;
    for (const CloudEval& c : clouds) size += c[v].available ? c[v].distances_m.size() : 0;
    t.distances_m.reserve(size);
    for (const CloudEval& c : clouds) {
      if (!c[v].available) {
        if (t.unavailable_reason.empty()) t.unavailable_reason = c[v].unavailable_reason;
        continue;
      }
      t.available = true;
      t.distances_m.insert(t.distances_m.end(), c[v].distances_m.begin(), c[v].distances_m.end());
    }
    if (t.available) t.unavailable_reason.clear();
    t.stats = summarize(t.distances_m, config.within_m);
  }
  return total;
}

CloudEvaluator::CloudEvaluator(GroundTruth truth, CloudEvalConfig config)
    : config_(config),
      surfaces_(std::move(truth.mesh.triangles)),
      trajectory_(std::move(truth.trajectory)),
      people_(std::move(truth.people)) {}

core::Expected<CloudEval> CloudEvaluator::evaluate(const core::Cloud& cloud) const {
  if (surfaces_.size() == 0) {
    return core::make_error(ErrorCode::kInvalidArgument,
                            "the ground truth has no surfaces (world_mesh.ply has no faces)");
  }
  CloudEval e;
  e.points = cloud.size();
  const std::size_t n = e.points;
  const bool has_time = cloud.time_ns.size() == n && any_nonzero(cloud.time_ns);
  const bool has_range = cloud.range_m.size() == n && any_nonzero(cloud.range_m);
  if (config_.anchor) {
    if (cloud.origin.time == core::MonoTime{}) {
      return core::make_error(ErrorCode::kInvalidArgument,
                              "the cloud has no origin time (3DTK files carry none), so it cannot "
                              "be anchored to the true trajectory; score it as stored (yawscanctl "
                              "eval cloud --no-anchor)");
    }
    if (trajectory_.empty()) {
      return core::make_error(ErrorCode::kNotFound,
                              "anchoring needs the true trajectory (trajectory.csv); without it "
                              "the cloud can only be scored as stored (yawscanctl eval cloud "
                              "--no-anchor)");
    }
    const auto truth = trajectory_.base_pose_at(cloud.origin.time);
    if (!truth) {
      return core::make_error(ErrorCode::kInvalidArgument,
                              "the scan's origin time " + seconds_text(cloud.origin.time) +
                                  " (CLOCK_MONOTONIC) is outside trajectory.csv's " +
                                  seconds_text(trajectory_.samples().front().time) + " .. " +
                                  seconds_text(trajectory_.samples().back().time) +
                                  ": is the cloud from this simulator run?");
    }
    e.anchored = true;
    e.anchor = truth->isometry() * cloud.origin.isometry().inverse();
    e.start_offset_m = (truth->translation - cloud.origin.translation).norm();
    e.start_turn_rad = truth->rotation.angularDistance(cloud.origin.rotation);
  }
  if (!people_.empty() && has_time && trajectory_.empty()) {
    return core::make_error(ErrorCode::kNotFound,
                            "leaving people out needs trajectory.csv (it maps CLOCK_MONOTONIC "
                            "to the simulated time of people.csv)");
  }
  auto made = variant_points(cloud, Variant::kMade);
  if (!made) return tl::unexpected(made.error());
  std::optional<PathFootprint> paths;
  if (!people_.empty()) {
    e.people_by = has_time ? PeopleBy::kTime : PeopleBy::kPath;
    if (!has_time) paths.emplace(people_, config_.person_radius_m);
  }

  // Which points count: the same for every variant.
  std::vector<std::uint8_t> keep(n, 0);
  const double r2 = config_.person_radius_m * config_.person_radius_m;
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3d p = e.anchor * (*made)[i];
    if ((has_range && !(static_cast<double>(cloud.range_m[i]) >= config_.min_range_m)) ||
        !p.allFinite()) {
      ++e.ignored_short_range;
      continue;
    }
    bool near = false;
    if (paths) {
      near = paths->near(p.head<2>());
    } else if (!people_.empty()) {
      const SimTime ts = *trajectory_.sim_time_at(core::mono_from_ns(cloud.time_ns[i]));
      for (std::size_t k = 0; k < people_.size() && !near; ++k) {
        const auto at = people_.position_at(k, ts);
        near = at && (p.head<2>() - *at).squaredNorm() < r2;
      }
    }
    if (near) {
      ++e.excluded_people;
      continue;
    }
    keep[i] = 1;
  }
  e.evaluated = n - e.ignored_short_range - e.excluded_people;

  for (Variant v : kVariants) {
    VariantEval& out = e.variants[static_cast<std::size_t>(v)];
    auto points = v == Variant::kMade ? std::move(made) : variant_points(cloud, v);
    if (!points) {
      if (points.error().code != ErrorCode::kUnavailable) return tl::unexpected(points.error());
      out.unavailable_reason = points.error().message;
      continue;
    }
    out.available = true;
    out.distances_m.reserve(e.evaluated);
    for (std::size_t i = 0; i < n; ++i) {
      if (keep[i] == 0) continue;
      const Vector3d p = e.anchor * (*points)[i];
      out.distances_m.push_back(p.allFinite() ? static_cast<float>(surfaces_.distance(p))
                                              : std::numeric_limits<float>::infinity());
    }
    out.stats = summarize(out.distances_m, config_.within_m);
  }
  return e;
}

}  // namespace yawscan::eval
