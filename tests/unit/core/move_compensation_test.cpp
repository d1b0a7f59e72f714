// MoveCompensator: LMS lines measured by a turning drive on a driving base, synthesized from the
// true geometry (ranges to the walls of a box room at each beam's own time), must land back on
// those walls; invalid beams, missing drive or pose history, extrapolation, interlaced lines.
#include "yawscan/core/move_compensation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace yawscan::core {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr std::int64_t kStartNs = 20'000'000'000;  // the histories start at 20 s
constexpr double kLmsPeriodS = 1.0 / 75.0;         // one mirror revolution

MonoTime at_s(double s) { return mono_from_ns(kStartNs + std::llround(s * 1e9)); }
double seconds(MonoTime t) { return static_cast<double>(to_ns(t) - kStartNs) * 1e-9; }

// The true motion. The drive turns at a constant rate; the base drives an arc (0.5 m/s, 30 deg/s)
// on a slight slope, or (straight) slides at a constant velocity while turning — a motion that a
// constant-velocity extrapolation reproduces exactly.
struct Truth {
  double drive_rate = 75 * kDeg;
  double drive0 = 0.4;
  double v = 0.5, omega = 30 * kDeg;
  bool arc = true;

  double drive(double s) const { return drive0 + drive_rate * s; }
  StampedPose pose(double s) const {
    const double yaw = 0.3 + omega * s;
    StampedPose p;
    p.time = at_s(s);
    p.rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                 Eigen::AngleAxisd(0.04, Eigen::Vector3d::UnitY()) *
                 Eigen::AngleAxisd(-0.02, Eigen::Vector3d::UnitX());
    if (arc) {
      const double r = v / omega;
      p.translation = {0.4 + r * (std::sin(yaw) - std::sin(0.3)),
                       -0.3 - r * (std::cos(yaw) - std::cos(0.3)), 0.1};
    } else {
      p.translation = Eigen::Vector3d(0.4, -0.3, 0.1) + s * Eigen::Vector3d(v, 0.1, -0.02);
    }
    return p;
  }
};

ScannerMount tilted_mount() {
  ScannerMount m;
  m.pattern = ScanPattern::kYawing;
  m.drive_in_base = Eigen::Translation3d(0.12, -0.04, 0.55) *
                    Eigen::AngleAxisd(1.5 * kDeg, Eigen::Vector3d::UnitX()) *
                    Eigen::AngleAxisd(-0.8 * kDeg, Eigen::Vector3d::UnitY());
  m.lms_in_drive = {0.035, 0.01, 0.11};
  m.range_bias_m = 0.025;
  return m;
}

// A box room: outward normals n, walls at n . p = d.
struct Plane {
  Eigen::Vector3d n;
  double d;
};
const std::vector<Plane>& room() {
  static const std::vector<Plane> planes = {
      {{1, 0, 0}, 6.0},  {{-1, 0, 0}, 5.5}, {{0, 1, 0}, 4.5},
      {{0, -1, 0}, 4.0}, {{0, 0, 1}, 3.2},  {{0, 0, -1}, 0.3},
  };
  return planes;
}

struct Hit {
  double distance = 0;
  int plane = -1;
};
Hit cast(const Eigen::Vector3d& o, const Eigen::Vector3d& dir) {
  Hit best{std::numeric_limits<double>::infinity(), -1};
  for (std::size_t i = 0; i < room().size(); ++i) {
    const Plane& p = room()[i];
    const double along = p.n.dot(dir);
    if (along <= 0) continue;
    const double t = (p.d - p.n.dot(o)) / along;
    if (t < best.distance) best = {t, static_cast<int>(i)};
  }
  return best;
}

// One LMS line as the decoder delivers it. Beam i lies at start + i step; with `revolutions` > 1
// the line is interlaced: beam i is measured in revolution i % revolutions, so beam times are not
// monotone in the index.
struct SynthLine {
  std::vector<float> range, intensity;
  std::vector<MonoTime> time;
  std::vector<int> plane;
  std::vector<Eigen::Vector3d> truth;  // the world point each beam hit
  double start = 0, step = 0;
  LineBeams beams() const { return {range, intensity, time, start, step}; }
};

SynthLine make_line(const Truth& truth, const ScannerMount& mount, double t0_s,
                    std::size_t count = 361, double step = 0.5 * kDeg, int revolutions = 1) {
  SynthLine l;
  l.start = 0.0;
  l.step = step;
  for (std::size_t i = 0; i < count; ++i) {
    const double phi = l.start + static_cast<double>(i) * step;
    const int rev = static_cast<int>(i) % revolutions;
    const MonoTime t = at_s(t0_s + (phi / (2 * kPi) + rev) * kLmsPeriodS);
    const double s = seconds(t);  // the beam's exact (rounded to ns) time
    const BeamRay ray = beam_in_base(mount, truth.drive(s), phi);
    const Eigen::Isometry3d world_from_base = truth.pose(s).isometry();
    const Eigen::Vector3d o = world_from_base * ray.origin;
    const Eigen::Vector3d dir = world_from_base.linear() * ray.direction;
    const Hit hit = cast(o, dir);
    l.range.push_back(static_cast<float>(hit.distance + mount.range_bias_m));
    l.intensity.push_back(static_cast<float>(i % 7) / 7.0f);
    l.time.push_back(t);
    l.plane.push_back(hit.plane);
    l.truth.push_back(o + hit.distance * dir);
  }
  return l;
}

// The drive's encoder at 1 kHz and the base's odometry at 100 Hz over [from, to] seconds.
AngleHistory drive_history(const Truth& truth, double from_s, double to_s) {
  AngleHistory h(8192);
  for (std::int64_t ms = std::llround(from_s * 1e3); ms <= std::llround(to_s * 1e3); ++ms) {
    const double s = static_cast<double>(ms) * 1e-3;
    h.add(at_s(s), truth.drive(s));
  }
  return h;
}
PoseBuffer pose_history(const Truth& truth, double from_s, double to_s) {
  PoseBuffer b;
  for (std::int64_t cs = std::llround(from_s * 1e2); cs <= std::llround(to_s * 1e2); ++cs) {
    b.add(truth.pose(static_cast<double>(cs) * 1e-2));
  }
  return b;
}

double plane_error(const Eigen::Vector3d& p, int plane) {
  return std::abs(room()[static_cast<std::size_t>(plane)].n.dot(p) -
                  room()[static_cast<std::size_t>(plane)].d);
}

struct Errors {
  double plane = 0, truth = 0, sensor = 0, theta = 0;
};

// Checks every projected point of `l` against the truth; returns the largest errors.
Errors check_points(const Truth& truth, const ScannerMount& mount, const SynthLine& l,
                    std::span<const CloudPoint> points) {
  Errors e;
  for (const CloudPoint& p : points) {
    const std::size_t i = p.beam;
    EXPECT_LT(i, l.range.size());
    if (i >= l.range.size()) continue;
    const double s = seconds(l.time[i]);
    const double phi = l.start + static_cast<double>(i) * l.step;
    const Eigen::Vector3d world = p.world.cast<double>();
    e.plane = std::max(e.plane, plane_error(world, l.plane[i]));
    e.truth = std::max(e.truth, (world - l.truth[i]).norm());
    const Eigen::Vector3d want_sensor = point_in_drive(mount, truth.drive(s), phi, l.range[i]);
    e.sensor = std::max(e.sensor, (p.sensor.cast<double>() - want_sensor).norm());
    EXPECT_GE(p.theta_rad, 0.0f);
    EXPECT_LT(p.theta_rad, static_cast<float>(2 * kPi));  // as a float: below 2 pi
    const double want_theta = std::fmod(truth.drive(s), 2 * kPi);
    double dtheta = std::abs(static_cast<double>(p.theta_rad) - want_theta);
    dtheta = std::min(dtheta, 2 * kPi - dtheta);
    e.theta = std::max(e.theta, dtheta);
    EXPECT_EQ(p.time, l.time[i]);
    EXPECT_FLOAT_EQ(p.phi_rad, static_cast<float>(phi));
    EXPECT_NEAR(p.range_m, static_cast<double>(l.range[i]) - mount.range_bias_m, 1e-6);
    EXPECT_EQ(p.intensity, l.intensity[i]);
    EXPECT_EQ(p.line, 0u);
  }
  return e;
}

MoveCompensationConfig config_for(const ScannerMount& mount) {
  MoveCompensationConfig c;
  c.mount = mount;
  return c;
}

TEST(MoveCompensation, EveryBeamLandsOnTheWallItHitAtItsOwnTime) {
  const Truth truth;
  const ScannerMount mount = tilted_mount();
  const AngleHistory drive = drive_history(truth, 0.0, 6.0);
  const PoseBuffer poses = pose_history(truth, 0.0, 6.0);
  MoveCompensator mc(config_for(mount));
  std::vector<CloudPoint> out(361);
  Errors worst;
  std::size_t total = 0;
  bool wrapped_low = false, wrapped_high = false;
  // Lines over more than a turn of the drive (5 s at 75 deg/s), at odd times.
  for (int k = 0; k < 40; ++k) {
    const double t0 = 0.1 + 0.1234567 * k;
    const SynthLine l = make_line(truth, mount, t0);
    const LineResult r = mc.project(l.beams(), drive, poses, out);
    ASSERT_EQ(r.status, LineStatus::kOk) << k;
    ASSERT_EQ(r.points, 361u);
    EXPECT_EQ(r.out_of_range, 0u);
    EXPECT_EQ(r.pose_status, PoseLookup::kInterpolated);
    EXPECT_EQ(r.pose_gap, Nanos{0});
    EXPECT_EQ(r.t_min, l.time.front());
    EXPECT_EQ(r.t_max, l.time.back());
    const MonoTime mid = r.t_min + (r.t_max - r.t_min) / 2;
    EXPECT_NEAR(r.drive_mid_rad, truth.drive(seconds(mid)), 2e-9);  // unwrapped
    EXPECT_LT((r.first_pose.translation - truth.pose(seconds(r.t_min)).translation).norm(), 1e-5);
    EXPECT_LT((r.mid_pose.translation - truth.pose(seconds(mid)).translation).norm(), 1e-5);
    EXPECT_LT(r.mid_pose.rotation.angularDistance(truth.pose(seconds(mid)).rotation), 1e-9);
    EXPECT_EQ(r.mid_pose.time, mid);
    const Errors e = check_points(truth, mount, l, std::span(out).first(r.points));
    worst.plane = std::max(worst.plane, e.plane);
    worst.truth = std::max(worst.truth, e.truth);
    worst.sensor = std::max(worst.sensor, e.sensor);
    worst.theta = std::max(worst.theta, e.theta);
    total += r.points;
    for (std::size_t i = 0; i < r.points; ++i) {
      wrapped_low |= out[i].theta_rad < 0.5f;
      wrapped_high |= out[i].theta_rad > 5.5f;
    }
  }
  EXPECT_EQ(total, 40u * 361u);
  EXPECT_LT(worst.plane, 1e-4);
  EXPECT_LT(worst.truth, 1e-4);
  EXPECT_LT(worst.sensor, 1e-5);
  EXPECT_LT(worst.theta, 1e-6);
  EXPECT_TRUE(wrapped_low && wrapped_high);  // the lines went round: theta wrapped to [0, 2 pi)
}

// The same check is able to fail: projecting every beam of a line from the line's first beam's
// drive angle and base pose (no compensation), or only the base's pose fixed, puts points
// centimetres (millimetres) off the walls.
TEST(MoveCompensation, WithoutCompensationThePointsMissTheWallsByFarMoreThanTheTolerance) {
  const Truth truth;
  const ScannerMount mount = tilted_mount();
  double no_comp = 0, no_base_comp = 0;
  for (int k = 0; k < 40; ++k) {
    const SynthLine l = make_line(truth, mount, 0.1 + 0.1234567 * k);
    const double s0 = seconds(l.time.front());
    const Eigen::Isometry3d first = truth.pose(s0).isometry() * mount.drive_in_base;
    for (std::size_t i = 0; i < l.range.size(); ++i) {
      const double phi = l.start + static_cast<double>(i) * l.step;
      const double s = seconds(l.time[i]);
      no_comp = std::max(
          no_comp,
          plane_error(first * point_in_drive(mount, truth.drive(s0), phi, l.range[i]), l.plane[i]));
      no_base_comp = std::max(
          no_base_comp,
          plane_error(first * point_in_drive(mount, truth.drive(s), phi, l.range[i]), l.plane[i]));
    }
  }
  EXPECT_GT(no_comp, 0.02);
  EXPECT_GT(no_base_comp, 0.002);
}

TEST(MoveCompensation, InterlacedLinesOverTwoRevolutionsAreStillExact) {
  const Truth truth;
  const ScannerMount mount = tilted_mount();
  const AngleHistory drive = drive_history(truth, 0.0, 3.0);
  const PoseBuffer poses = pose_history(truth, 0.0, 3.0);
  MoveCompensator mc(config_for(mount));
  std::vector<CloudPoint> out(721);
  for (const double t0 : {0.5, 1.377, 2.5}) {
    // 0.25 deg from two 0.5 deg revolutions: even beams in the first, odd ones 13.3 ms later.
    const SynthLine l = make_line(truth, mount, t0, 721, 0.25 * kDeg, 2);
    ASSERT_GT(l.time[1], l.time[2]);  // not monotone in the index
    const LineResult r = mc.project(l.beams(), drive, poses, out);
    ASSERT_EQ(r.status, LineStatus::kOk);
    ASSERT_EQ(r.points, 721u);
    EXPECT_EQ(r.t_min, l.time[0]);
    EXPECT_EQ(r.t_max, l.time[719]);  // the last odd beam
    const Errors e = check_points(truth, mount, l, std::span(out).first(r.points));
    EXPECT_LT(e.plane, 1e-4);
    EXPECT_LT(e.truth, 1e-4);
    EXPECT_LT(e.sensor, 1e-5);
    EXPECT_LT(e.theta, 1e-6);
  }
}

TEST(MoveCompensation, InvalidRangesAreDroppedAndCounted) {
  const Truth truth;
  const ScannerMount mount = tilted_mount();
  const AngleHistory drive = drive_history(truth, 0.0, 2.0);
  const PoseBuffer poses = pose_history(truth, 0.0, 2.0);
  MoveCompensationConfig config = config_for(mount);
  config.min_range_m = 0.2;
  config.max_range_m = 30.0;
  MoveCompensator mc(config);
  SynthLine l = make_line(truth, mount, 1.0);
  l.range[0] = std::numeric_limits<float>::quiet_NaN();    // the first and last beams: the span
  l.range[360] = std::numeric_limits<float>::quiet_NaN();  // is that of the valid ones
  l.range[7] = 0.19f;                                      // nearer than min
  l.range[11] = 30.5f;                                     // farther than max
  l.range[12] = std::numeric_limits<float>::infinity();
  l.range[13] = 0.2f;  // exactly min and max are kept
  l.range[14] = 30.0f;
  std::vector<CloudPoint> out(361);
  const LineResult r = mc.project(l.beams(), drive, poses, out);
  ASSERT_EQ(r.status, LineStatus::kOk);
  EXPECT_EQ(r.points, 356u);
  EXPECT_EQ(r.out_of_range, 5u);
  EXPECT_EQ(r.t_min, l.time[1]);
  EXPECT_EQ(r.t_max, l.time[359]);
  std::vector<std::uint16_t> beams;
  for (std::size_t i = 0; i < r.points; ++i) beams.push_back(out[i].beam);
  for (const int dropped : {0, 7, 11, 12, 360}) {
    EXPECT_EQ(std::count(beams.begin(), beams.end(), dropped), 0) << dropped;
  }
  EXPECT_TRUE(std::is_sorted(beams.begin(), beams.end()));  // in beam order
  EXPECT_EQ(beams[9], 13u);                                 // 1-6, 8-10, 13
  EXPECT_NEAR(out[9].range_m, 0.2 - mount.range_bias_m, 1e-6);
  for (std::size_t i = 0; i < r.points; ++i) {
    if (out[i].beam != 13 && out[i].beam != 14) {
      EXPECT_LT(plane_error(out[i].world.cast<double>(), l.plane[out[i].beam]), 1e-4);
    }
  }
}

TEST(MoveCompensation, ALineWithoutAValidBeamIsEmpty) {
  const Truth truth;
  const ScannerMount mount = tilted_mount();
  const AngleHistory drive = drive_history(truth, 0.0, 2.0);
  const PoseBuffer poses = pose_history(truth, 0.0, 2.0);
  MoveCompensator mc(config_for(mount));
  SynthLine l = make_line(truth, mount, 1.0);
  std::fill(l.range.begin(), l.range.end(), std::numeric_limits<float>::quiet_NaN());
  std::vector<CloudPoint> out(361);
  const LineResult r = mc.project(l.beams(), drive, poses, out);
  EXPECT_EQ(r.status, LineStatus::kEmpty);
  EXPECT_EQ(r.points, 0u);
  EXPECT_EQ(r.out_of_range, 361u);
}

TEST(MoveCompensation, NoDriveWhenItsHistoryDoesNotCoverTheWholeLine) {
  const Truth truth;
  const ScannerMount mount = tilted_mount();
  const PoseBuffer poses = pose_history(truth, 0.0, 2.0);
  MoveCompensator mc(config_for(mount));
  const SynthLine l = make_line(truth, mount, 1.0);  // 1.000 .. 1.00667 s
  std::vector<CloudPoint> out(361);
  for (const auto& [from, to] : {std::pair{1.002, 2.0}, std::pair{0.0, 1.005}}) {
    const AngleHistory drive = drive_history(truth, from, to);
    const LineResult r = mc.project(l.beams(), drive, poses, out);
    EXPECT_EQ(r.status, LineStatus::kNoDrive) << from << " " << to;
    EXPECT_EQ(r.points, 0u);
  }
  const LineResult r = mc.project(l.beams(), AngleHistory(), poses, out);
  EXPECT_EQ(r.status, LineStatus::kNoDrive);
}

TEST(MoveCompensation, NoPoseWhenTheBaseHistoryDoesNotCoverTheLineWithTheGap) {
  const Truth truth;
  const ScannerMount mount = tilted_mount();
  const AngleHistory drive = drive_history(truth, 0.0, 2.0);
  MoveCompensator mc(config_for(mount));
  const SynthLine l = make_line(truth, mount, 1.0);
  std::vector<CloudPoint> out(361);
  {  // poses start 10 ms after the line's first beam
    const PoseBuffer poses = pose_history(truth, 1.01, 2.0);
    const LineResult r = mc.project(l.beams(), drive, poses, out);
    EXPECT_EQ(r.status, LineStatus::kNoPose);
    EXPECT_EQ(r.pose_status, PoseLookup::kTooOld);
    EXPECT_EQ(r.pose_gap, at_s(1.01) - l.time.front());
    EXPECT_EQ(r.points, 0u);
  }
  {  // poses end 60 ms before it: beyond the 50 ms extrapolation
    const PoseBuffer poses = pose_history(truth, 0.0, 0.94);
    const LineResult r = mc.project(l.beams(), drive, poses, out);
    EXPECT_EQ(r.status, LineStatus::kNoPose);
    EXPECT_EQ(r.pose_status, PoseLookup::kTooNew);
    EXPECT_EQ(r.pose_gap, l.time.front() - at_s(0.94));
  }
  {  // no pose at all
    const LineResult r = mc.project(l.beams(), drive, PoseBuffer(), out);
    EXPECT_EQ(r.status, LineStatus::kNoPose);
    EXPECT_EQ(r.pose_status, PoseLookup::kEmpty);
  }
}

TEST(MoveCompensation, ExtrapolatesThePoseWithinTheBoundAndSaysSo) {
  Truth truth;
  truth.arc = false;  // constant velocity: the extrapolation is exact
  const ScannerMount mount = tilted_mount();
  const AngleHistory drive = drive_history(truth, 0.0, 2.0);
  const PoseBuffer poses = pose_history(truth, 0.0, 0.98);  // ends 20 ms before the line
  MoveCompensator mc(config_for(mount));
  const SynthLine l = make_line(truth, mount, 1.0);
  std::vector<CloudPoint> out(361);
  const LineResult r = mc.project(l.beams(), drive, poses, out);
  ASSERT_EQ(r.status, LineStatus::kOk);
  EXPECT_EQ(r.pose_status, PoseLookup::kExtrapolated);
  EXPECT_EQ(r.pose_gap, l.time.back() - at_s(0.98));  // the largest: at the last beam
  EXPECT_EQ(r.points, 361u);
  const Errors e = check_points(truth, mount, l, std::span(out).first(r.points));
  EXPECT_LT(e.plane, 1e-4);
  EXPECT_LT(e.truth, 1e-4);
}

TEST(MoveCompensation, ThetaIsBelowTwoPiEvenForADriveJustBelowZero) {
  // A drive standing at -1e-9 rad wraps to 2 pi - 1e-9, which a float rounds up to 2 pi.
  Truth truth;
  truth.drive_rate = 0.0;
  truth.drive0 = -1e-9;
  const ScannerMount mount = tilted_mount();
  const AngleHistory drive = drive_history(truth, 0.0, 2.0);
  const PoseBuffer poses = pose_history(truth, 0.0, 2.0);
  MoveCompensator mc(config_for(mount));
  const SynthLine l = make_line(truth, mount, 1.0);
  std::vector<CloudPoint> out(361);
  const LineResult r = mc.project(l.beams(), drive, poses, out);
  ASSERT_EQ(r.status, LineStatus::kOk);
  for (std::size_t i = 0; i < r.points; ++i) {
    EXPECT_GE(out[i].theta_rad, 0.0f);
    ASSERT_LT(out[i].theta_rad, static_cast<float>(2 * kPi)) << i;
  }
}

TEST(MoveCompensation, AtTheDrivesTopSpeedTheKnotBlendStaysWithinATenthOfAMillimetre) {
  // 720 deg/s: 0.34 deg between knots, whose linear blend shortens a point 8 m off the axis by
  // 8 m (0.006 rad)^2 / 8 = 0.04 mm at most.
  Truth truth;
  truth.drive_rate = 720 * kDeg;
  const ScannerMount mount = tilted_mount();
  const AngleHistory drive = drive_history(truth, 0.0, 2.0);
  const PoseBuffer poses = pose_history(truth, 0.0, 2.0);
  MoveCompensator mc(config_for(mount));
  std::vector<CloudPoint> out(361);
  double worst = 0;
  for (int k = 0; k < 12; ++k) {
    const SynthLine l = make_line(truth, mount, 0.1 + 0.1234567 * k);
    const LineResult r = mc.project(l.beams(), drive, poses, out);
    ASSERT_EQ(r.status, LineStatus::kOk);
    worst = std::max(worst, check_points(truth, mount, l, std::span(out).first(r.points)).truth);
  }
  EXPECT_LT(worst, 1e-4);
}

TEST(MoveCompensation, PoseAtBlendsTheLastLinesKnotsAndNothingAfterAFailedLine) {
  const Truth truth;
  const ScannerMount mount = tilted_mount();
  const AngleHistory drive = drive_history(truth, 0.0, 2.0);
  const PoseBuffer poses = pose_history(truth, 0.0, 1.5);
  MoveCompensator mc(config_for(mount));
  std::vector<CloudPoint> out(361);
  const SynthLine l = make_line(truth, mount, 1.0);
  ASSERT_EQ(mc.project(l.beams(), drive, poses, out).status, LineStatus::kOk);
  const MonoTime t = l.time[100];
  EXPECT_EQ(mc.pose_at(t).time, t);
  EXPECT_LT((mc.pose_at(t).translation - truth.pose(seconds(t)).translation).norm(), 1e-5);
  // A line the poses do not cover leaves no knots behind (not half of its own and half of the
  // last line's).
  const SynthLine late = make_line(truth, mount, 1.7);
  ASSERT_EQ(mc.project(late.beams(), drive, poses, out).status, LineStatus::kNoPose);
  EXPECT_EQ(mc.pose_at(late.time[100]).time, MonoTime{});
}

TEST(MoveCompensation, OnlyAsManyPointsAsOutHasRoomFor) {
  const Truth truth;
  const ScannerMount mount = tilted_mount();
  const AngleHistory drive = drive_history(truth, 0.0, 2.0);
  const PoseBuffer poses = pose_history(truth, 0.0, 2.0);
  MoveCompensator mc(config_for(mount));
  const SynthLine l = make_line(truth, mount, 1.0);
  std::vector<CloudPoint> out(100);
  const LineResult r = mc.project(l.beams(), drive, poses, out);
  EXPECT_EQ(r.status, LineStatus::kOk);
  EXPECT_EQ(r.points, 100u);
  EXPECT_EQ(out[99].beam, 99u);
}

}  // namespace
}  // namespace yawscan::core
