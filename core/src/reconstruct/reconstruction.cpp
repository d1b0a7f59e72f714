#include "yawscan/core/reconstruct/reconstruction.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace yawscan::core::reconstruct {

namespace {

StampedPose moved(const StampedPose& p, const Eigen::Isometry3d& t) {
  StampedPose out = p;
  const Eigen::Isometry3d m = t * p.isometry();
  out.rotation = Eigen::Quaterniond(m.linear()).normalized();
  out.translation = m.translation();
  return out;
}

// The model a scan registers against: the `k` scans nearest to `p` among those `reference` marks
// (the first and the registered ones), nearest first.
std::vector<std::size_t> nearest_scans(const std::vector<Cloud>& model,
                                       const std::vector<bool>& reference, const Eigen::Vector3d& p,
                                       int k) {
  std::vector<std::pair<double, std::size_t>> by_distance;
  for (std::size_t i = 0; i < model.size(); ++i)
    if (reference[i]) by_distance.push_back({(model[i].origin.translation - p).squaredNorm(), i});
  std::sort(by_distance.begin(), by_distance.end());
  by_distance.resize(std::min(by_distance.size(), std::size_t(std::max(1, k))));
  std::vector<std::size_t> out;
  for (const auto& [d, i] : by_distance) out.push_back(i);
  return out;
}

// Clouds in one whose line numbers stay distinct per cloud (so each keeps its line/beam
// organisation for normals).
Cloud merged(const std::vector<const Cloud*>& clouds) {
  Cloud out;
  out.mount = clouds.front()->mount;
  out.origin = clouds.front()->origin;
  std::uint32_t line_offset = 0;
  for (const Cloud* c : clouds) {
    std::uint32_t lines = 0;
    for (std::size_t j = 0; j < c->size(); ++j) {
      CloudPoint q = c->point(j);
      q.line += line_offset;
      lines = std::max(lines, c->line[j] + 1);
      out.push(q);
    }
    // The track, line for line, so that each point keeps its own cloud's scanner position.
    for (std::uint32_t l = 0; l <= lines; ++l)
      out.push_track(l < c->track.size() ? c->track[l] : c->origin);
    line_offset += lines + 1;  // a gap: the last line of one cloud is no neighbour of the next
  }
  return out;
}

// The odometry's path along `scan`'s track after its origin (a scan made while driving is
// referred to a line within it): what a pose at the origin has still to account for.
double track_after_origin(const Cloud& scan) {
  double length = 0.0;
  Eigen::Vector3d last = scan.origin.translation;
  for (const StampedPose& p : scan.track) {
    if (p.time <= scan.origin.time) continue;
    length += (p.translation - last).norm();
    last = p.translation;
  }
  return length;
}

registration::OdometryBounds plus(const registration::OdometryBounds& a,
                                  const registration::OdometryBounds& b) {
  return {a.horizontal_m + b.horizontal_m, a.vertical_m + b.vertical_m, a.yaw_rad + b.yaw_rad,
          a.tilt_rad + b.tilt_rad};
}

// Per component, the smaller.
registration::OdometryBounds least(const registration::OdometryBounds& a,
                                   const registration::OdometryBounds& b) {
  return {std::min(a.horizontal_m, b.horizontal_m), std::min(a.vertical_m, b.vertical_m),
          std::min(a.yaw_rad, b.yaw_rad), std::min(a.tilt_rad, b.tilt_rad)};
}

double path_length(const std::vector<Eigen::Vector2d>& path) {
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) length += (path[i + 1] - path[i]).norm();
  return length;
}

}  // namespace

std::vector<Eigen::Vector2d> truncated(const std::vector<Eigen::Vector2d>& path, double max_m) {
  if (max_m <= 0.0 || path.empty()) return path;
  std::vector<Eigen::Vector2d> out{path.front()};
  double left = max_m;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double leg = (path[i + 1] - path[i]).norm();
    if (leg >= left) {
      if (left > 0.0) out.push_back(path[i] + (left / leg) * (path[i + 1] - path[i]));
      return out;
    }
    out.push_back(path[i + 1]);
    left -= leg;
  }
  return out;
}

registration::OdometryBounds grown_bounds(const registration::OdometryBounds& base,
                                          const registration::OdometryBounds& per_m,
                                          double driven_m) {
  registration::OdometryBounds b = base;
  b.horizontal_m += driven_m * per_m.horizontal_m;
  b.vertical_m += driven_m * per_m.vertical_m;
  b.yaw_rad += driven_m * per_m.yaw_rad;
  b.tilt_rad += driven_m * per_m.tilt_rad;
  return b;
}

registration::OdometryBounds relative_drift(
    const registration::OdometryBounds& anchor_drift,
    const std::vector<registration::OdometryBounds>& reference_drifts) {
  registration::OdometryBounds relative{0, 0, 0, 0};
  const auto widest = [](double& to, double a, double b) { to = std::max(to, std::abs(a - b)); };
  for (const registration::OdometryBounds& r : reference_drifts) {
    widest(relative.horizontal_m, anchor_drift.horizontal_m, r.horizontal_m);
    widest(relative.vertical_m, anchor_drift.vertical_m, r.vertical_m);
    widest(relative.yaw_rad, anchor_drift.yaw_rad, r.yaw_rad);
    widest(relative.tilt_rad, anchor_drift.tilt_rad, r.tilt_rad);
  }
  return relative;
}

registration::OdometryBounds plausible_bounds(
    const registration::OdometryBounds& anchor_drift,
    const std::vector<registration::OdometryBounds>& reference_drifts,
    const registration::OdometryBounds& per_m, double driven_m,
    const registration::OdometryBounds& margin) {
  return plus(grown_bounds(relative_drift(anchor_drift, reference_drifts), per_m, driven_m),
              margin);
}

bool allowed_by(const registration::OdometryBounds& coarse,
                const registration::OdometryBounds& fine, const Eigen::Isometry3d& guess,
                const Eigen::Isometry3d& found) {
  const Eigen::Isometry3d change = guess.inverse() * found;
  const Eigen::Vector3d moved = found.translation() - guess.translation();
  const double turned = std::abs(std::atan2(change.linear()(1, 0), change.linear()(0, 0)));
  // Tilt: the angle between the two poses' up axes.
  const double up_cos = std::clamp(guess.linear().col(2).dot(found.linear().col(2)), -1.0, 1.0);
  return moved.head<2>().norm() <= coarse.horizontal_m + fine.horizontal_m &&
         std::abs(moved.z()) <= coarse.vertical_m + fine.vertical_m &&
         turned <= coarse.yaw_rad + fine.yaw_rad &&
         std::acos(up_cos) <= coarse.tilt_rad + fine.tilt_rad;
}

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::kNoOpenTree:
      return "no_open_tree";
    case StopReason::kUnreachable:
      return "unreachable";
    case StopReason::kMaxScans:
      return "max_scans";
    case StopReason::kOutsideMap:
      return "outside_map";
    default:
      return "none";
  }
}

Cloud transformed(const Cloud& cloud, const Eigen::Isometry3d& t) {
  Cloud out = cloud;
  const Eigen::Matrix3f r = t.linear().cast<float>();
  const Eigen::Vector3f d = t.translation().cast<float>();
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Eigen::Vector3f p = r * Eigen::Vector3f(out.x[i], out.y[i], out.z[i]) + d;
    out.x[i] = p.x();
    out.y[i] = p.y();
    out.z[i] = p.z();
  }
  out.origin = moved(cloud.origin, t);
  for (StampedPose& p : out.track) p = moved(p, t);
  return out;
}

Reconstruction::Reconstruction(ReconstructionConfig config)
    : config_(std::move(config)),
      topology_(config_.planner),
      grid_(config_.grid_min, config_.grid_max, config_.hex_map.cell_m) {}

void Reconstruction::follow_odometry(const Cloud& scan) {
  const auto to = [&](const Eigen::Vector3d& p) {
    if (last_odometry_) odometry_path_m_ += (p - *last_odometry_).norm();
    last_odometry_ = p;
  };
  // The track in line order (a scan's origin may lie within it: its reference time).
  for (const StampedPose& p : scan.track) to(p.translation);
  if (scan.track.empty()) to(scan.origin.translation);
}

Reconstruction::Registered Reconstruction::register_scan(const Cloud& scan,
                                                         const Eigen::Isometry3d& guess,
                                                         double driven_m,
                                                         const registration::OdometryBounds& fit,
                                                         bool retry_weak) {
  const Cloud in_guess = transformed(scan, guess * scan.origin.isometry().inverse());
  const std::vector<std::size_t> nearest =
      nearest_scans(model_, reference_, in_guess.origin.translation, config_.model_scans);
  std::vector<const Cloud*> clouds;
  std::vector<registration::OdometryBounds> drifts;
  for (const std::size_t i : nearest) {
    clouds.push_back(&model_[i]);
    drifts.push_back(drift_[i]);
  }
  Registered out = register_against(merged(clouds), drifts, in_guess, guess, driven_m, fit);
  // New ground (through a door, round a corner) overlaps the stops' scans little: refused there,
  // or accepted on few pairs, the scan is registered once more with the last one made on the way
  // that was accepted, which saw that ground from a metre or two away. Its pose then drifts from
  // that scan's.
  const bool drive_near =
      last_drive_ && config_.drive_reference_m > 0.0 &&
      (last_drive_->cloud.origin.translation - in_guess.origin.translation).head<2>().norm() <=
          config_.drive_reference_m;
  const bool weak =
      !out.accepted || (retry_weak && out.result.icp.correspondences < config_.weak_fit_pairs);
  if (weak && drive_near) {
    clouds.push_back(&last_drive_->cloud);
    drifts.push_back(last_drive_->drift);
    Registered with = register_against(merged(clouds), drifts, in_guess, guess, driven_m, fit);
    if (with.accepted &&
        (!out.accepted || (with.within_bounds &&
                           with.result.icp.correspondences > out.result.icp.correspondences))) {
      with.drive_reference = true;
      with.drift = plus(last_drive_->drift, fit);
      return with;
    }
  }
  return out;
}

Reconstruction::Registered Reconstruction::register_against(
    const Cloud& reference, const std::vector<registration::OdometryBounds>& drifts,
    const Cloud& in_guess, const Eigen::Isometry3d& guess, double driven_m,
    const registration::OdometryBounds& fit) const {
  Registered out;
  // What the odometry's error model allows, and about the guess the drift relative to the
  // references (widened when they were fitted long before).
  out.plausible = plausible_bounds(anchor_drift_, drifts, config_.bounds_per_m, driven_m,
                                   config_.accept_margin);
  const registration::OdometryBounds relative = relative_drift(anchor_drift_, drifts);
  // Coarse to fine: thinned scans within `bounds` first, then every selected point within tight
  // bounds about the coarse result.
  const auto fit_within = [&](const registration::OdometryBounds& bounds) {
    if (config_.coarse_voxel_m <= 0.0) {  // one pass, every selected point within `bounds`
      registration::PairConfig one = config_.registration;
      one.bounds = bounds;
      return registration::register_pair(reference, in_guess, one);
    }
    registration::PairConfig coarse = config_.registration;
    coarse.bounds = bounds;
    coarse.selection.voxel_m = std::max(coarse.selection.voxel_m, config_.coarse_voxel_m);
    coarse.model_voxel_m = std::max(coarse.model_voxel_m, 0.5 * config_.coarse_voxel_m);
    const registration::PairResult first = registration::register_pair(reference, in_guess, coarse);
    registration::PairConfig fine = config_.registration;
    fine.bounds = config_.fine_bounds;
    registration::PairResult r =
        registration::register_pair(reference, transformed(in_guess, first.icp.transform), fine);
    r.icp.iterations += first.icp.iterations;
    return r;
  };
  const auto fits = [&](const registration::PairResult& r, std::size_t pairs) {
    return r.icp.correspondences >= pairs && r.icp.rmse_m <= config_.max_rmse_m;
  };
  const auto plausible = [&](const registration::PairResult& r) {
    return allowed_by(out.plausible, registration::OdometryBounds{0, 0, 0, 0}, guess,
                      r.reading_pose);
  };
  // The search: the odometry's bounds about the guess, widened by the drift relative to the
  // references.
  const registration::OdometryBounds search =
      plus(grown_bounds(config_.registration.bounds, config_.bounds_per_m, driven_m), relative);
  out.result = fit_within(search);
  out.within_bounds = plausible(out.result);
  out.accepted = out.within_bounds && fits(out.result, config_.min_correspondences);
  if (!out.within_bounds) {
    // A result the odometry's error model does not allow is a slide (along a corridor, a row of
    // doors) or a wrong minimum, however well it fits; or the chain the guess came from went
    // wrong. The best fit the model allows stands if it is good; only if none is (the search
    // within the bounds may leave them too) is the found one taken, on many pairs and fitting
    // better (relocalised).
    const registration::PairResult near = fit_within(out.plausible);
    const bool near_within = plausible(near);
    if (near_within && fits(near, config_.min_correspondences)) {
      out.result = near;
      out.within_bounds = out.accepted = true;
    } else {
      out.relocalised = out.accepted =
          fits(out.result, config_.min_relocalisation_correspondences) &&
          (!near_within || out.result.icp.rmse_m < near.icp.rmse_m) &&
          allowed_by(search, config_.fine_bounds, guess, out.result.reading_pose);
    }
  }
  out.drift = anchor_drift_;
  if (out.accepted) {
    registration::OdometryBounds references = drifts.front();
    for (const auto& d : drifts) references = least(references, d);
    out.drift = plus(references, fit);
  }
  return out;
}

Localisation Reconstruction::localise(const Cloud& raw) {
  Localisation out;
  follow_odometry(raw);
  const Eigen::Isometry3d odom = raw.origin.isometry();
  out.pose = guess(odom);
  if (model_.empty() || !config_.register_scans || odometry_path_m_ < config_.localise_every_m)
    return out;
  std::vector<std::int32_t> grid;
  std::vector<std::uint8_t> masked;
  const bool any = mask_dynamic(raw, config_.mask, grid, masked).masked > 0;
  // Driven to its origin: the path so far less the part of its track after the origin.
  const double after = track_after_origin(raw);
  const Cloud scan = any ? without_masked(raw, masked) : raw;
  const Registered r =
      register_scan(scan, out.pose, odometry_path_m_ - after, config_.drive_fit_bounds, false);
  out.tried = true;
  out.registration = r.result;
  out.within_bounds = r.within_bounds;
  out.registered = r.accepted;
  out.relocalised = r.relocalised;
  out.drift = r.drift;
  out.plausible = r.plausible;
  out.drive_reference = r.drive_reference;
  if (out.registered) {
    out.pose = r.result.reading_pose;
    last_drive_ = DriveReference{transformed(scan, out.pose * odom.inverse()), r.drift};
    anchor_drift_ = r.drift;
    anchor_pose_ = out.pose;
    anchor_odometry_ = odom;
    odometry_path_m_ = after;  // since the anchor, its origin
    unregistered_m_ = 0.0;
    anchored_while_driving_ = true;
  }
  return out;
}

ReconstructionStep Reconstruction::add_scan(const Cloud& raw) {
  ReconstructionStep step;
  step.scan = int(model_.size());

  // §6.1: the movers' few lines out.
  std::vector<std::int32_t> grid;
  std::vector<std::uint8_t> masked;
  step.masked = mask_dynamic(raw, config_.mask, grid, masked).masked;
  const Cloud scan = step.masked > 0 ? without_masked(raw, masked) : raw;

  // §3: registered against the registered scans nearest the odometry's guess (chained from the
  // last accepted registration). A refused scan stands at its odometry's pose in the model and
  // the maps but is no reference: its error would pass on to every scan that fits it.
  const Eigen::Isometry3d odom = scan.origin.isometry();
  follow_odometry(scan);
  Eigen::Isometry3d pose = model_.empty() ? odom : guess(odom);
  step.guess = pose;
  if (!model_.empty() && config_.register_scans) {
    // How far the robot drove since the last accepted registration: the odometry's path through
    // the scans it was given, at least the paths it was told to drive (unless a scan made on the
    // way was accepted: its odometry path since is the whole of it).
    const double planned = anchored_while_driving_ ? 0.0 : unregistered_m_ + path_length(driving_);
    const double driven = std::max(odometry_path_m_, planned);
    const Registered r = register_scan(scan, pose, driven, config_.stop_fit_bounds, true);
    step.registration = r.result;
    step.within_bounds = r.within_bounds;
    step.registered = r.accepted;
    step.relocalised = r.relocalised;
    step.drive_reference = r.drive_reference;
    step.plausible = r.plausible;
    anchor_drift_ = r.drift;  // unchanged when refused
    if (r.accepted) pose = r.result.reading_pose;
    unregistered_m_ = step.registered ? 0.0 : driven;
  }
  // A refused scan's pose is the guess: chaining from it is chaining from the anchor.
  anchor_pose_ = pose;
  anchor_odometry_ = odom;
  if (model_.empty() || step.registered || !config_.register_scans) odometry_path_m_ = 0.0;
  anchored_while_driving_ = false;
  step.pose = pose;
  step.drift = anchor_drift_;
  model_.push_back(transformed(scan, pose * odom.inverse()));
  poses_.push_back(pose);
  drift_.push_back(anchor_drift_);
  reference_.push_back(model_.size() == 1 || step.registered || !config_.register_scans);

  // §4.1: the hexahedral map about the scanner, merged into the mobility grid.
  const Eigen::Vector3d scanner = (pose * scan.mount.drive_in_base).translation();
  if (!accumulator_) {
    HexMapConfig hex = config_.hex_map;
    hex.floor_z_m = pose.translation().z();
    // The hexahedral map's cells are the mobility grid's: merging reads each at its middle.
    accumulator_.emplace(HexMapAccumulator::covering(config_.grid_min, config_.grid_max, hex));
  }
  accumulator_->add(registration::world_points(model_.back()), scanner);
  hex_ = accumulator_->map(scanner);
  grid_.merge(hex_);
  const Eigen::Vector2d here = pose.translation().head<2>();
  // Where the robot drove and stands is free, whatever the scans say now (a table's top unseen
  // from afar, seen from beneath it): the way back out stays open.
  for (std::size_t i = 0; i + 1 < driving_.size(); ++i)
    grid_.mark_track(driving_[i], driving_[i + 1]);
  if (!driving_.empty()) grid_.mark_track(driving_.back(), here);
  if (!driving_.empty()) {  // the way in, for retreat()
    arrived_by_ = driving_;
    arrived_by_.push_back(here);
  }
  driving_.clear();
  grid_.mark_free(here, config_.hex_map.robot_radius_m);
  visited_.push_back(here);
  topology_.add_scan(hex_);

  if (hex_.scanner_cell < 0 || int(model_.size()) >= config_.max_scans) {
    step.done = true;
    step.stop_reason = hex_.scanner_cell < 0 ? StopReason::kOutsideMap : StopReason::kMaxScans;
    return step;
  }
  // §4.2 / §6.2 (or the frontier), then a path; unreachable targets are dropped and replaced.
  step.stop_reason = StopReason::kUnreachable;
  // Equation 3's r as the robot would drive it: path lengths over the mobility grid.
  Travel travel;
  std::vector<float> field;
  if (config_.plan_by_path && config_.strategy == Strategy::kPaper) {
    field = grid_.distances(here);
    travel = [&](const Eigen::Vector2d& p) {
      return grid_.travel(field, p, config_.path.goal_tolerance_m);
    };
  }
  for (int attempt = 0; attempt < config_.max_rejections; ++attempt) {
    Plan plan;
    if (config_.strategy == Strategy::kPaper) {
      plan = topology_.next(hex_, travel);
    } else if (auto f = grid_.nearest_frontier(here, visited_, config_.frontier)) {
      plan.decision = Decision::kBest;
      plan.target = *f;
    }
    if (plan.decision == Decision::kStop) {
      step.stop_reason = StopReason::kNoOpenTree;
      break;
    }
    if (auto p = grid_.path(here, plan.target, config_.path)) {
      step.plan = plan;
      step.path = truncated(*p, config_.max_leg_m);
      driving_ = step.path;
      leg_start_ = 0;
      leg_end_ = step.path.back().isApprox(p->back()) ? plan.target : step.path.back();
      leg_target_ = plan.target;
      step.stop_reason = StopReason::kNone;
      return step;
    }
    ++step.rejected;
    topology_.reject(plan.target);
    visited_.push_back(plan.target);  // the frontier baseline skips it from now on
  }
  step.done = true;
  return step;
}

std::optional<std::vector<Eigen::Vector2d>> Reconstruction::replan(
    const Eigen::Vector2d& from, std::size_t reached,
    const std::vector<Eigen::Vector2d>& obstacles) {
  if (driving_.empty()) return std::nullopt;
  // Round each echo by obstacle_radius_m, but never over the cell the robot stands in (an echo
  // the grid let it come closer to than that: a corner it cut).
  MotionGrid grid = grid_;
  for (const Eigen::Vector2d& p : obstacles) {
    const double r = std::min(config_.obstacle_radius_m, (p - from).norm() - grid_.cell_m());
    if (r > 0.0) grid = grid.with_obstacles({p}, r);
  }
  // To the step's goal (a path ends within goal_tolerance_m of its goal: aimed at the last
  // path's end instead, replans would creep away from it).
  auto path = grid.path(from, leg_end_, config_.path);
  if (!path) {
    abandon_leg(from, reached);
    return std::nullopt;
  }
  // What was driven: the current path's waypoints passed, then to here; then the way round.
  driving_.resize(std::min(leg_start_ + reached, driving_.size()));
  leg_start_ = driving_.size();
  driving_.insert(driving_.end(), path->begin(), path->end());
  return path;
}

void Reconstruction::abandon_leg(const Eigen::Vector2d& from, std::size_t reached) {
  if (driving_.empty()) return;
  topology_.reject(leg_target_);
  visited_.push_back(leg_target_);
  driving_.resize(std::min(leg_start_ + reached, driving_.size()));
  driving_.push_back(from);
  leg_start_ = driving_.size() - 1;
}

std::vector<Eigen::Vector2d> Reconstruction::retreat(const Eigen::Vector2d& from,
                                                     double length_m) const {
  std::vector<Eigen::Vector2d> back{from};
  double left = length_m;
  for (std::size_t k = arrived_by_.size(); k-- > 0 && left > 0.0;) {
    const Eigen::Vector2d step = arrived_by_[k] - back.back();
    const double d = step.norm();
    if (d < 1e-9) continue;
    if (d > left) {
      back.push_back(back.back() + step * (left / d));
      break;
    }
    back.push_back(arrived_by_[k]);
    left -= d;
  }
  if (back.size() < 2) back.clear();
  return back;
}

}  // namespace yawscan::core::reconstruct
