// The reconstruction loop on the simulated robot, stop and scan (paper 000 §6.2): the robot
// stands, takes a whole yawing scan (static_scan.hpp, the people walking on meanwhile), hands it
// to core::reconstruct::Reconstruction in its odometry's frame, and drives the path it gets back
// with velocity commands (core::reconstruct::PathFollower, from where the robot believes it is;
// each a CAN VelocityCommand frame the simulated base decodes and executes) and an odometry that
// drifts (scale and heading error per metre, seeded), until the loop says done. The base's sonar
// ring (BaseSimConfig's, cast in the world with its people; SonarFrames at 10 Hz) stops the robot
// for what stands in its way: it waits for a person to pass, then plans round the echoes
// (Reconstruction::replan), and where no way round is left it scans where it stands. The drive
// is simulated line by line (the LMS's 75 Hz; one command per line period): the heading's error
// grows as the robot goes, and the turning
// scanner makes a 1 deg scan every 4.8 s on the way, each line cast from the true pose of its
// time and placed by the odometry's, which the loop's localise() registers; an accepted one
// corrects where the robot believes it is, and the rest of the path is driven from there. Time
// advances by the scan's duration and by a line period per step of the drive at the configured
// speeds (where the people are).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "yawscan/core/reconstruct/path_follower.hpp"
#include "yawscan/core/reconstruct/reconstruction.hpp"
#include "yawscan/sim/base_model.hpp"
#include "yawscan/sim/static_scan.hpp"
#include "yawscan/sim/world/ray_caster.hpp"

namespace yawscan::sim {

// The scans the loop takes: the fan at 0.5 deg (361 beams) and a line every 0.5 deg of the drive
// (720 per turn), 19.2 s per scan. Coverage is judged at 3 cm: at 1 deg a surface 6 m away is
// sampled every 10 cm and most of it is more than 3 cm from a point; at 0.5 deg, every 5 cm.
StaticScanConfig reconstruction_scan();

// The mobility grid spanning the world's walls with a margin (the robot knows no more).
void span_walls(core::reconstruct::ReconstructionConfig& loop, const world::World& world,
                double margin_m = 2.0);

// The hexahedral map's expected point density (HexMapConfig's line and beam steps) for `scan`.
void match_scan(core::reconstruct::HexMapConfig& hex, const StaticScanConfig& scan);

// The scans made while driving: the daemon's, 360 lines x 181 beams (1 deg x 1 deg), 4.8 s.
StaticScanConfig driving_scan();

struct ReconstructRunConfig {
  StaticScanConfig scan = reconstruction_scan();  // mount, lines, beams (time_s set per scan)
  StaticScanConfig drive_scan = driving_scan();   // made on the way (time_s set per scan)
  bool scan_while_driving = true;                 // false: stop and scan alone
  double speed_m_s = 0.3;  // the follower's top speeds (its period: a drive scan's line)
  double turn_rad_s = 0.5;
  core::reconstruct::FollowerConfig follower;  // the rest of the follower's configuration
  BaseSimConfig base;         // the sonar ring (on the rim: the loop's robot radius) and CAN ids
  double wait_s = 3.0;        // blocked this long, the robot plans round what the sonar sees
  int max_replans = 5;        // per leg; then it scans where it stands
  double retreat_if_m = 0.3;  // a leg given up this close to its start: the robot backs out ...
  double retreat_m = 1.0;     // ... this far the way it came (Reconstruction::retreat)
  double odometry_scale_error = 0.02;      // distance driven reads this much long
  double odometry_yaw_error_rad_m = 0.01;  // heading error per metre driven
  std::uint32_t seed = 1;                  // the beams' noise
};

struct ScanRecord {
  Eigen::Isometry3d truth, odometry, registered;
  double time_s = 0.0;         // when the scan started
  double path_before_m = 0.0;  // driven (true) before it, replans and retreats included
  core::reconstruct::ReconstructionStep step;
};

// A scan made on the way that the loop registered (Localisation::tried).
struct LocalisationRecord {
  int after_scan = 0;                 // on the path from this stop's scan
  Eigen::Isometry3d truth, odometry;  // at its origin (its middle line)
  double time_s = 0.0;                // its middle line's time
  core::reconstruct::Localisation localisation;
};

struct ReconstructRun {
  std::vector<ScanRecord> scans;
  std::vector<LocalisationRecord> localisations;
  int drive_scans = 0;     // made on the way, tried or not
  int sonar_stops = 0;     // times the sonar stopped the robot
  int replans = 0;         // paths planned round what it saw
  int legs_cut = 0;        // legs ended where the robot stood (no way round)
  int retreats = 0;        // of those, given up at their start: it backed out the way it came
  double blocked_s = 0.0;  // standing for the sonar, in all
  // The nearest the robot drove at a person: their centre ahead of its, within its radius across
  // and outside its footprint, while its motion closed on them at least as much as theirs did
  // (m; infinity: never; below the two radii, 0.55 m, they touched). The simulated people do not
  // look: they walk into the robot, standing or driving.
  double closest_person_m = std::numeric_limits<double>::infinity();
  double path_m = 0.0;             // driven, true
  double time_s = 0.0;             // simulated, to the last scan's end
  bool stopped_by_itself = false;  // the planner ran out of trees (frontiers)
  core::reconstruct::StopReason stop_reason = core::reconstruct::StopReason::kNone;
};

// Runs `loop` from the world's start pose. `on_scan` (may be empty) sees each record as it is made;
// `on_cloud` (may be empty) each scan as the loop placed it, in the model's frame: a stop's
// registered and masked (the model's newest), one made on the way where it was localised (the
// odometry's, corrected by the last accepted registration, its own if accepted).
ReconstructRun run_reconstruction(const world::RayCaster& caster,
                                  core::reconstruct::Reconstruction& loop,
                                  const ReconstructRunConfig& config,
                                  const std::function<void(const ScanRecord&)>& on_scan = {},
                                  const std::function<void(const core::Cloud&)>& on_cloud = {});

}  // namespace yawscan::sim
