// Cloud evaluation on synthetic scans of a box room from a known moving base: made points lie on
// the walls, uncompensated and rotation-only ones do not (in that order), anchoring removes the
// odometry's drift before the scan, people and short ranges are left out, statistics are right.
#include "yawscan/eval/cloud_eval.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace yawscan::eval {
namespace {

using Eigen::Vector3d;

const Vector3d kRoomMin(0, 0, 0);
const Vector3d kRoomMax(10, 8, 3);

// The room's six faces, two triangles each.
std::vector<Triangle> room_triangles() {
  const Vector3d& a = kRoomMin;
  const Vector3d& b = kRoomMax;
  std::vector<Triangle> t;
  const auto quad = [&](Vector3d p, Vector3d q, Vector3d r, Vector3d s) {
    t.push_back({p, q, r});
    t.push_back({p, r, s});
  };
  quad({a.x(), a.y(), a.z()}, {b.x(), a.y(), a.z()}, {b.x(), b.y(), a.z()}, {a.x(), b.y(), a.z()});
  quad({a.x(), a.y(), b.z()}, {b.x(), a.y(), b.z()}, {b.x(), b.y(), b.z()}, {a.x(), b.y(), b.z()});
  quad({a.x(), a.y(), a.z()}, {b.x(), a.y(), a.z()}, {b.x(), a.y(), b.z()}, {a.x(), a.y(), b.z()});
  quad({a.x(), b.y(), a.z()}, {b.x(), b.y(), a.z()}, {b.x(), b.y(), b.z()}, {a.x(), b.y(), b.z()});
  quad({a.x(), a.y(), a.z()}, {a.x(), b.y(), a.z()}, {a.x(), b.y(), b.z()}, {a.x(), a.y(), b.z()});
  quad({b.x(), a.y(), a.z()}, {b.x(), b.y(), a.z()}, {b.x(), b.y(), b.z()}, {b.x(), a.y(), b.z()});
  return t;
}

// Where a ray from inside the room leaves it.
double exit_distance(const Vector3d& o, const Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 1e-12) best = std::min(best, (kRoomMax[k] - o[k]) / d[k]);
    if (d[k] < -1e-12) best = std::min(best, (kRoomMin[k] - o[k]) / d[k]);
  }
  return best;
}

struct Scene {
  double speed_m_s = 0.0;   // the base drives along world x ...
  double turn_rad_s = 0.0;  // ... while it turns at this rate
  Vector3d start{3.0, 3.5, 0.0};
  double start_yaw_rad = 0.2;
  Eigen::Isometry3d drift = Eigen::Isometry3d::Identity();  // odometry = drift * truth
  std::int64_t start_ns = 1'000'000'000'000;                // CLOCK_MONOTONIC of the first point
  double sim_offset_s = 995.0;                              // mono - t_s
  double duration_s = 4.0;
  int lines = 100;
  int beams = 37;
};

Eigen::Isometry3d drive_in_base() {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.translation() = Vector3d(0.1, 0.0, 0.55);
  return m;
}

Eigen::Isometry3d true_pose(const Scene& s, double t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = s.start + Vector3d(s.speed_m_s * t, 0, 0);
  p.linear() = Eigen::AngleAxisd(s.start_yaw_rad + s.turn_rad_s * t, Vector3d::UnitZ()).matrix();
  return p;
}

core::StampedPose stamped(const Eigen::Isometry3d& p, core::MonoTime time) {
  core::StampedPose s;
  s.time = time;
  s.rotation = Eigen::Quaterniond(p.linear()).normalized();
  s.translation = p.translation();
  return s;
}

core::MonoTime mono_at(const Scene& s, double t) {
  return core::mono_from_ns(s.start_ns + std::llround(t * 1e9));
}

double line_period(const Scene& s) { return s.duration_s / s.lines; }
double beam_time(const Scene& s, int line, int beam) {
  return (line + static_cast<double>(beam) / s.beams) * line_period(s);
}

// A yawing scan (fan vertical, the drive turning once) of the room from the moving base, every
// point exactly on a wall; `truth` receives each point's true position.
core::Cloud make_cloud(const Scene& s, std::vector<Vector3d>* truth = nullptr) {
  core::Cloud c;
  c.mount.drive_in_base = drive_in_base();
  c.origin = stamped(s.drift * true_pose(s, 0.0), mono_at(s, 0.0));
  for (int l = 0; l < s.lines; ++l) {
    const double mid = beam_time(s, l, s.beams / 2);
    c.push_track(stamped(s.drift * true_pose(s, mid), mono_at(s, mid)));
    for (int b = 0; b < s.beams; ++b) {
      const double t = beam_time(s, l, b);
      const double drive = 2 * std::numbers::pi * t / s.duration_s;
      const double phi = std::numbers::pi * b / (s.beams - 1);
      const Vector3d dir = Eigen::AngleAxisd(drive, Vector3d::UnitZ()) *
                           Vector3d(std::sin(phi), 0.0, -std::cos(phi));
      const Eigen::Isometry3d sensor_in_world = true_pose(s, t) * drive_in_base();
      const double range =
          exit_distance(sensor_in_world.translation(), sensor_in_world.linear() * dir);
      const Vector3d sensor = range * dir;
      const Vector3d world = sensor_in_world * sensor;
      core::CloudPoint p;
      p.world = (s.drift * world).cast<float>();
      p.sensor = sensor.cast<float>();
      p.range_m = static_cast<float>(range);
      p.theta_rad = static_cast<float>(drive);
      p.phi_rad = static_cast<float>(phi);
      p.time = mono_at(s, t);
      p.line = static_cast<std::uint32_t>(l);
      p.beam = static_cast<std::uint16_t>(b);
      c.push(p);
      if (truth) truth->push_back(world);
    }
  }
  return c;
}

Trajectory make_trajectory(const Scene& s) {
  std::vector<TrajectorySample> samples;
  for (int k = -50; k <= static_cast<int>(s.duration_s * 100) + 50; ++k) {
    const double t = 0.01 * k;
    samples.push_back({mono_at(s, t),
                       SimTime(core::to_seconds(mono_at(s, t).time_since_epoch()) - s.sim_offset_s),
                       stamped(true_pose(s, t), mono_at(s, t))});
  }
  return Trajectory(std::move(samples));
}

GroundTruth make_truth(const Scene& s, People people = {}) {
  GroundTruth g;
  g.mesh.triangles = room_triangles();
  g.trajectory = make_trajectory(s);
  g.people = std::move(people);
  return g;
}

CloudEval evaluate(const Scene& s, const core::Cloud& c, CloudEvalConfig config = {},
                   People people = {}) {
  const CloudEvaluator ev(make_truth(s, std::move(people)), config);
  auto e = ev.evaluate(c);
  EXPECT_TRUE(e) << e.error().message;
  return e ? *e : CloudEval{};
}

TEST(CloudEval, MadeLiesOnTheWallsRotationOnlyOffThemAndUncompensatedFarther) {
  Scene s;
  s.speed_m_s = 0.3;
  s.turn_rad_s = 0.4;
  const core::Cloud c = make_cloud(s);
  const CloudEval e = evaluate(s, c);
  EXPECT_EQ(e.points, c.size());
  EXPECT_EQ(e.evaluated, c.size());
  const DistanceStats& made = e[Variant::kMade].stats;
  const DistanceStats& rot = e[Variant::kRotationOnly].stats;
  const DistanceStats& unc = e[Variant::kUncompensated].stats;
  ASSERT_TRUE(e[Variant::kRotationOnly].available);
  ASSERT_TRUE(e[Variant::kUncompensated].available);
  EXPECT_EQ(made.count, c.size());
  EXPECT_LT(made.max_m, 2e-5);  // float storage only
  EXPECT_DOUBLE_EQ(made.within_fraction, 1.0);
  EXPECT_GT(rot.rms_m, 0.05);
  EXPECT_GT(unc.rms_m, 2.0 * rot.rms_m);
  EXPECT_GT(unc.p95_m, rot.p95_m);
  EXPECT_LT(unc.within_fraction, rot.within_fraction);
}

TEST(CloudEval, RotationOnlyIsExactForATurnOnTheSpot) {
  Scene s;
  s.turn_rad_s = 0.5;
  const CloudEval e = evaluate(s, make_cloud(s));
  EXPECT_LT(e[Variant::kRotationOnly].stats.max_m, 2e-5);
  EXPECT_GT(e[Variant::kUncompensated].stats.rms_m, 0.3);
}

TEST(CloudEval, RotationOnlyIsUncompensatedWhenTheBaseDoesNotTurn) {
  Scene s;
  s.speed_m_s = 0.4;
  const CloudEval e = evaluate(s, make_cloud(s));
  const auto& rot = e[Variant::kRotationOnly].distances_m;
  const auto& unc = e[Variant::kUncompensated].distances_m;
  ASSERT_EQ(rot.size(), unc.size());
  for (std::size_t i = 0; i < rot.size(); ++i) ASSERT_NEAR(rot[i], unc[i], 1e-5) << i;
  EXPECT_GT(e[Variant::kUncompensated].stats.rms_m, 0.1);
  EXPECT_LT(e[Variant::kMade].stats.max_m, 2e-5);
}

TEST(CloudEval, AnchoringRemovesTheOdometryDriftBeforeTheScan) {
  Scene s;
  s.speed_m_s = 0.3;
  s.turn_rad_s = 0.4;
  s.drift = Eigen::Translation3d(0.7, -0.4, 0.0) * Eigen::AngleAxisd(0.15, Vector3d::UnitZ());
  const core::Cloud c = make_cloud(s);
  const CloudEval anchored = evaluate(s, c);
  EXPECT_TRUE(anchored.anchored);
  EXPECT_LT(anchored[Variant::kMade].stats.max_m, 2e-5);
  // A = T_true(t0) * origin^-1 = drift^-1.
  EXPECT_LT((anchored.anchor.matrix() - s.drift.inverse().matrix()).norm(), 1e-9);
  const Eigen::Isometry3d start = true_pose(s, 0.0);
  EXPECT_NEAR(anchored.start_offset_m,
              (start.translation() - (s.drift * start).translation()).norm(), 1e-9);
  EXPECT_NEAR(anchored.start_turn_rad, 0.15, 1e-9);

  CloudEvalConfig no_anchor;
  no_anchor.anchor = false;
  const CloudEval as_stored = evaluate(s, c, no_anchor);
  EXPECT_FALSE(as_stored.anchored);
  EXPECT_GT(as_stored[Variant::kMade].stats.rms_m, 0.1);
  // Uncompensated from the true start pose is the same whatever the drift was.
  Scene no_drift = s;
  no_drift.drift = Eigen::Isometry3d::Identity();
  const CloudEval reference = evaluate(no_drift, make_cloud(no_drift));
  EXPECT_NEAR(anchored[Variant::kUncompensated].stats.rms_m,
              reference[Variant::kUncompensated].stats.rms_m, 1e-4);
}

TEST(CloudEval, WithoutAnchoringNoTrajectoryIsNeeded) {
  Scene s;
  s.turn_rad_s = 0.3;
  GroundTruth g;
  g.mesh.triangles = room_triangles();
  CloudEvalConfig config;
  config.anchor = false;
  const CloudEvaluator ev(std::move(g), config);
  auto e = ev.evaluate(make_cloud(s));
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_LT((*e)[Variant::kMade].stats.max_m, 2e-5);
  EXPECT_TRUE(e->anchor.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(CloudEval, AnchoringRefusesWithoutTheTrajectoryOrOutsideIt) {
  Scene s;
  GroundTruth g;
  g.mesh.triangles = room_triangles();
  auto none = CloudEvaluator(std::move(g)).evaluate(make_cloud(s));
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, core::ErrorCode::kNotFound);

  Scene later = s;
  later.start_ns += 3'600'000'000'000;  // an hour after the run
  auto outside = CloudEvaluator(make_truth(s)).evaluate(make_cloud(later));
  ASSERT_FALSE(outside);
  EXPECT_EQ(outside.error().code, core::ErrorCode::kInvalidArgument);
  EXPECT_NE(outside.error().message.find("4600.000000 s"), std::string::npos)
      << outside.error().message;
}

TEST(CloudEval, LeavesOutPointsNearAPersonAtThePointsTime) {
  Scene s;
  s.turn_rad_s = 0.2;
  std::vector<Vector3d> truth;
  const core::Cloud c = make_cloud(s, &truth);
  // Person 0 stands by the west wall; person 1 walks along the north wall during the scan, from
  // x = 1 to x = 9 between simulated times 5 s and 9 s (the scan's 1000 s .. 1004 s on
  // CLOCK_MONOTONIC): only the time mapping puts it where the points are.
  std::vector<std::vector<People::Sample>> tracks(2);
  tracks[0] = {{0.0, {0.5, 4.0}}, {100.0, {0.5, 4.0}}};
  tracks[1] = {{5.0, {1.0, 7.6}}, {9.0, {9.0, 7.6}}};
  std::size_t expected = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double t_s =
        core::to_seconds(core::mono_from_ns(c.time_ns[i]).time_since_epoch()) - s.sim_offset_s;
    const Eigen::Vector2d walker(1.0 + 2.0 * (t_s - 5.0), 7.6);
    const bool near = (truth[i].head<2>() - Eigen::Vector2d(0.5, 4.0)).norm() < 0.6 ||
                      (truth[i].head<2>() - walker).norm() < 0.6;
    expected += near ? 1u : 0u;
  }
  ASSERT_GT(expected, 20u);
  const CloudEval e = evaluate(s, c, {}, People(tracks));
  EXPECT_EQ(e.people_by, PeopleBy::kTime);
  EXPECT_EQ(e.excluded_people, expected);
  EXPECT_EQ(e.evaluated, c.size() - expected);
  for (Variant v : kVariants) EXPECT_EQ(e[v].distances_m.size(), e.evaluated) << variant_name(v);

  CloudEvalConfig wider;
  wider.person_radius_m = 1.2;
  EXPECT_GT(evaluate(s, c, wider, People(tracks)).excluded_people, expected);
}

double distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                           const Eigen::Vector2d& b) {
  const double f = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (p - (a + f * (b - a))).norm();
}

TEST(CloudEval, ACloudWithoutTimesIsScoredAsStoredWithPeopleLeftOutAlongTheirPaths) {
  // As from a 3DTK file: world points and the origin pose only.
  Scene s;
  s.turn_rad_s = 0.2;
  std::vector<Vector3d> truth;
  core::Cloud c = make_cloud(s, &truth);
  for (auto* v : {&c.sx, &c.sy, &c.sz, &c.range_m}) std::fill(v->begin(), v->end(), 0.0f);
  std::fill(c.time_ns.begin(), c.time_ns.end(), 0);
  c.track.clear();
  c.origin.time = core::MonoTime{};
  std::vector<std::vector<People::Sample>> tracks(1);
  tracks[0] = {{5.0, {1.0, 7.6}}, {9.0, {9.0, 7.6}}};

  const CloudEvaluator anchoring(make_truth(s, People(tracks)));
  auto refused = anchoring.evaluate(c);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("no origin time"), std::string::npos);

  CloudEvalConfig as_stored;
  as_stored.anchor = false;
  const CloudEval e = evaluate(s, c, as_stored, People(tracks));
  EXPECT_EQ(e.people_by, PeopleBy::kPath);
  EXPECT_EQ(e.ignored_short_range, 0u);  // no ranges at all: nothing to filter by
  std::size_t surely = 0, maybe = 0;     // within 0.58 m / 0.6 m of the path
  for (const Vector3d& w : truth) {
    const double d = distance_to_segment(w.head<2>(), {1.0, 7.6}, {9.0, 7.6});
    surely += d < 0.58 ? 1u : 0u;
    maybe += d < 0.6 ? 1u : 0u;
  }
  ASSERT_GT(surely, 20u);
  EXPECT_GE(e.excluded_people, surely);
  EXPECT_LE(e.excluded_people, maybe);
  EXPECT_LT(e[Variant::kMade].stats.max_m, 2e-5);
  EXPECT_FALSE(e[Variant::kUncompensated].available);
  EXPECT_FALSE(e[Variant::kRotationOnly].available);
}

TEST(CloudEval, IgnoresPointsWithRangesBelowFiveCentimetres) {
  Scene s;
  core::Cloud c = make_cloud(s);
  for (std::size_t i = 0; i < 10; ++i) c.range_m[i * 7] = 0.01f;
  c.range_m[3] = 0.05f;  // at the limit: kept
  const CloudEval e = evaluate(s, c);
  EXPECT_EQ(e.ignored_short_range, 10u);
  EXPECT_EQ(e.evaluated, c.size() - 10);
}

TEST(CloudEval, VariantsWithoutTheirDataAreUnavailable) {
  Scene s;
  s.turn_rad_s = 0.3;
  core::Cloud no_track = make_cloud(s);
  no_track.track.clear();
  const CloudEval e1 = evaluate(s, no_track);
  EXPECT_TRUE(e1[Variant::kMade].available);
  EXPECT_TRUE(e1[Variant::kUncompensated].available);
  EXPECT_FALSE(e1[Variant::kRotationOnly].available);
  EXPECT_EQ(e1[Variant::kRotationOnly].unavailable_reason, "the cloud has no pose track");

  core::Cloud no_sensor = make_cloud(s);  // as from a 3DTK file: world points only
  std::fill(no_sensor.sx.begin(), no_sensor.sx.end(), 0.0f);
  std::fill(no_sensor.sy.begin(), no_sensor.sy.end(), 0.0f);
  std::fill(no_sensor.sz.begin(), no_sensor.sz.end(), 0.0f);
  const CloudEval e2 = evaluate(s, no_sensor);
  EXPECT_TRUE(e2[Variant::kMade].available);
  EXPECT_FALSE(e2[Variant::kUncompensated].available);
  EXPECT_FALSE(e2[Variant::kRotationOnly].available);
  EXPECT_EQ(e2[Variant::kUncompensated].unavailable_reason, "the cloud has no sensor coordinates");
}

TEST(CloudEval, RefusesAGroundTruthWithoutSurfaces) {
  Scene s;
  GroundTruth g = make_truth(s);
  g.mesh.triangles.clear();
  auto e = CloudEvaluator(std::move(g)).evaluate(make_cloud(s));
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, core::ErrorCode::kInvalidArgument);
}

TEST(VariantPoints, UncompensatedUsesTheOriginPoseForEveryPoint) {
  core::Cloud c;
  c.mount.drive_in_base = drive_in_base();
  c.origin = stamped(Eigen::Translation3d(1, 2, 0) * Eigen::AngleAxisd(0.5, Vector3d::UnitZ()),
                     core::mono_from_ns(0));
  core::CloudPoint p;
  p.sensor = {1.0f, 0.0f, 0.0f};
  p.time = core::mono_from_ns(2'000'000'000);
  c.push(p);
  auto pts = variant_points(c, Variant::kUncompensated);
  ASSERT_TRUE(pts) << pts.error().message;
  const Vector3d want = c.origin.isometry() * (drive_in_base() * Vector3d(1, 0, 0));
  EXPECT_LT(((*pts)[0] - want).norm(), 1e-12);
}

TEST(TrackRotation, SlerpsBetweenPosesAndContinuesTheEndSegmentsForOneSegment) {
  std::vector<core::StampedPose> track(2);
  track[0].time = core::mono_from_ns(1'000);
  track[0].rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Vector3d::UnitZ()));
  track[1].time = core::mono_from_ns(2'000);
  track[1].rotation = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Vector3d::UnitZ()));
  const auto yaw_at = [&](std::int64_t ns) {
    const Eigen::AngleAxisd a(track_rotation_at(track, core::mono_from_ns(ns)));
    return a.angle() * a.axis().z();
  };
  EXPECT_NEAR(yaw_at(1'250), 0.4, 1e-12);
  EXPECT_NEAR(yaw_at(500), -0.2, 1e-12);
  EXPECT_NEAR(yaw_at(-5'000), -0.6, 1e-12);  // held one segment before the first pose
  EXPECT_NEAR(yaw_at(2'500), 1.4, 1e-12);
  EXPECT_NEAR(yaw_at(9'000), 1.8, 1e-12);
  track.resize(1);
  EXPECT_NEAR(yaw_at(9'000), 0.2, 1e-12);
  EXPECT_TRUE(
      track_rotation_at({}, core::mono_from_ns(0)).isApprox(Eigen::Quaterniond::Identity()));
}

TEST(Summarize, GivesRmsMeanMedianP95MaxAndTheFractionWithin) {
  const DistanceStats s = summarize({0.10f, 0.02f, 0.04f, 0.01f, 0.03f}, 0.05);
  EXPECT_EQ(s.count, 5u);
  EXPECT_NEAR(s.rms_m, std::sqrt(0.0026), 1e-7);
  EXPECT_NEAR(s.mean_m, 0.04, 1e-7);
  EXPECT_NEAR(s.median_m, 0.03, 1e-7);
  EXPECT_NEAR(s.p95_m, 0.04 + 0.8 * 0.06, 1e-7);
  EXPECT_NEAR(s.max_m, 0.10, 1e-7);
  EXPECT_DOUBLE_EQ(s.within_fraction, 0.8);
  EXPECT_EQ(summarize({}, 0.05).count, 0u);
}

TEST(Combine, PoolsTheDistancesOfTheCloudsThatHaveTheVariant) {
  CloudEval a, b;
  a.points = 3;
  a.evaluated = 3;
  a.anchored = b.anchored = true;
  a.variants[0] = {true, "", {}, {0.1f, 0.2f, 0.3f}};
  a.variants[1] = {true, "", {}, {1.0f, 1.0f, 1.0f}};
  a.variants[2] = {false, "the cloud has no pose track", {}, {}};
  b.points = 2;
  b.evaluated = 1;
  b.excluded_people = 1;
  b.variants[0] = {true, "", {}, {0.4f}};
  b.variants[1] = {false, "the cloud has no sensor coordinates", {}, {}};
  b.variants[2] = {false, "the cloud has no pose track", {}, {}};
  const std::vector<CloudEval> both{a, b};
  const CloudEval t = combine(both);
  EXPECT_EQ(t.points, 5u);
  EXPECT_EQ(t.evaluated, 4u);
  EXPECT_EQ(t.excluded_people, 1u);
  EXPECT_TRUE(t.anchored);
  EXPECT_EQ(t[Variant::kMade].stats.count, 4u);
  EXPECT_NEAR(t[Variant::kMade].stats.max_m, 0.4, 1e-7);
  EXPECT_EQ(t[Variant::kUncompensated].stats.count, 3u);
  EXPECT_NEAR(t[Variant::kUncompensated].stats.mean_m, 1.0, 1e-7);
  EXPECT_FALSE(t[Variant::kRotationOnly].available);
  EXPECT_EQ(t[Variant::kRotationOnly].unavailable_reason, "the cloud has no pose track");
}

}  // namespace
}  // namespace yawscan::eval
