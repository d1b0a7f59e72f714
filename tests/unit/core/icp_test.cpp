// ICP (paper 000 §3, §3.2): the closed-form step recovers an exact transform; plain and modified
// ICP register room scans taken from two poses to within 1 cm and 0.1 deg from a wrong odometry
// guess; the modified gates (intensity, odometry region, error-vector size and direction) reject
// what they should and keep the result; degenerate input fails cleanly.
#include "yawscan/core/registration/icp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "synthetic_room.hpp"
#include "yawscan/core/registration/point_selection.hpp"

namespace yawscan::core::registration {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

Eigen::Isometry3d planar(double x, double y, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, 0.0);
  return t;
}

double angle_of(const Eigen::Isometry3d& t) { return Eigen::AngleAxisd(t.linear()).angle(); }

// A room scan from base pose (x, y, yaw) expressed in that base's own frame (the reading), with
// the table brighter than the walls.
Cloud local_scan(double x, double y, double yaw, std::uint32_t seed) {
  Cloud c = test::scan_room(ScanPattern::kYawing, x, y, yaw, 7, 1'000'000'000, 0.01, seed);
  const Eigen::Isometry3f to_local = planar(x, y, yaw).inverse().cast<float>();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f w(c.x[i], c.y[i], c.z[i]);
    c.intensity[i] = test::on_table({w.x(), w.y()}) ? 0.8f : 0.3f;
    const Eigen::Vector3f l = to_local * w;
    c.x[i] = l.x();
    c.y[i] = l.y();
    c.z[i] = l.z();
  }
  return c;
}

struct Pair {
  Cloud model, reading;
  Eigen::Isometry3d truth;  // reading -> model
};

Pair room_pair() {
  const Eigen::Isometry3d a = planar(3.0, 4.0, 0.2), b = planar(4.2, 3.1, 0.6);
  return {local_scan(3.0, 4.0, 0.2, 1), local_scan(4.2, 3.1, 0.6, 2), a.inverse() * b};
}

const Eigen::Vector3d kPivot(0.0, 0.0, 0.0);  // the base origin, in the reading frame

TEST(SolveRigid, RecoversAnExactTransform) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  truth.translation() = Eigen::Vector3d(0.5, -1.5, 2.0);
  CorrespondenceSums sums;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d d(u(rng), u(rng), u(rng));
    sums.add(d, truth * d);
  }
  const Eigen::Isometry3d t = solve_rigid(sums);
  EXPECT_LT((t.matrix() - truth.matrix()).norm(), 1e-9);
  EXPECT_NEAR(t.linear().determinant(), 1.0, 1e-12);
}

TEST(SolveRigid, NeverReturnsAReflection) {
  // Points on a plane and their mirror image across x = 0: the mirror fits them exactly but is a
  // reflection; the best rotation is the half turn about y, diag(-1, 1, -1), which maps the plane
  // z = 0 onto itself with x flipped.
  CorrespondenceSums sums;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      sums.add({double(i) + 1.0, double(j) - 4.0, 0.0}, {-double(i) - 1.0, double(j) - 4.0, 0.0});
  const Eigen::Isometry3d t = solve_rigid(sums);
  EXPECT_NEAR(t.linear().determinant(), 1.0, 1e-12);
  EXPECT_TRUE(t.linear().isApprox(Eigen::Vector3d(-1, 1, -1).asDiagonal().toDenseMatrix(), 1e-9))
      << t.linear();
  EXPECT_TRUE(solve_rigid(CorrespondenceSums{}).isApprox(Eigen::Isometry3d::Identity()));
}

TEST(SolvePlane, RecoversASmallTransformAndLeavesAnUnconstrainedDirectionAlone) {
  // Points on three planes (floor, two walls) moved by a small turn and shift; the pairs are the
  // moved points and the samples they came from. Gauss-Newton steps converge quadratically.
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d(0.2, -0.1, 1).normalized()).matrix();
  truth.translation() = Eigen::Vector3d(0.05, -0.03, 0.02);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> model;  // point, normal
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) {
      const double u = 0.25 * i, v = 0.15 * j;
      model.push_back({{u, v, 0.0}, Eigen::Vector3d::UnitZ()});
      model.push_back({{u, 0.0, v}, Eigen::Vector3d::UnitY()});
      model.push_back({{0.0, u, v}, Eigen::Vector3d::UnitX()});
    }
  Eigen::Isometry3d t = truth.inverse();  // moves the model onto the reading
  Eigen::Isometry3d estimate = Eigen::Isometry3d::Identity();
  for (int step = 0; step < 5; ++step) {
    PlaneSums sums;
    sums.centre = Eigen::Vector3d(1, 1, 1);
    for (const auto& [m, n] : model) {
      const Eigen::Vector3d d = estimate * (t * m);
      sums.add_plane(d, m, n);
    }
    estimate = solve_plane(sums) * estimate;
  }
  EXPECT_LT((estimate * t).translation().norm(), 1e-9);
  EXPECT_LT(Eigen::AngleAxisd((estimate * t).linear()).angle(), 1e-9);

  // A corridor's two walls and floor: its length (x) is unconstrained and gets no update, while
  // the sideways error is corrected in one step.
  PlaneSums corridor;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 10; ++j) {
      const double x = 0.2 * i, h = 0.2 * j;
      const Eigen::Vector3d shift(0.1, 0.04, 0.0);  // the reading: 10 cm along, 4 cm across
      corridor.add_plane(Eigen::Vector3d(x, -1.0, h) + shift, {x, -1.0, h},
                         Eigen::Vector3d::UnitY());
      corridor.add_plane(Eigen::Vector3d(x, 1.0, h) + shift, {x, 1.0, h},
                         -Eigen::Vector3d::UnitY());
      corridor.add_plane(Eigen::Vector3d(x, h - 1.0, 0.0) + shift, {x, h - 1.0, 0.0},
                         Eigen::Vector3d::UnitZ());
    }
  const Eigen::Isometry3d step = solve_plane(corridor);
  EXPECT_NEAR(step.translation().x(), 0.0, 1e-9);
  EXPECT_NEAR(step.translation().y(), -0.04, 1e-9);
  EXPECT_NEAR(step.translation().z(), 0.0, 1e-9);
  EXPECT_LT(Eigen::AngleAxisd(step.linear()).angle(), 1e-9);
  EXPECT_TRUE(solve_plane(PlaneSums{}).isApprox(Eigen::Isometry3d::Identity()));
}

TEST(SolvePlane, PointPairsAloneGiveTheRigidStep) {
  // Without planes the rows are point-to-point: a small exact transform is recovered by
  // iterating, as the SVD recovers it at once.
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = Eigen::AngleAxisd(0.03, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  truth.translation() = Eigen::Vector3d(-0.04, 0.02, 0.01);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 40; ++i) pts.push_back({u(rng), u(rng), u(rng)});
  Eigen::Isometry3d estimate = Eigen::Isometry3d::Identity();
  for (int step = 0; step < 5; ++step) {
    PlaneSums sums;
    for (const auto& d : pts) sums.add_point(estimate * d, truth * d);
    estimate = solve_plane(sums) * estimate;
  }
  EXPECT_LT((estimate.matrix() - truth.matrix()).norm(), 1e-9);
}

TEST(Icp, BothModesRegisterRoomScansFromAWrongGuess) {
  const Pair p = room_pair();
  const Eigen::Isometry3d guess = p.truth * planar(0.12, -0.08, 2.5 * kDeg);
  std::vector<std::uint32_t> sel;
  select_points(world_points(p.reading), Eigen::Vector3f(0, 0, 0.8f), Eigen::Vector3f::UnitZ(),
                {.sampling_ratio = 2.0}, sel);
  for (IcpMode mode : {IcpMode::kModified, IcpMode::kPlain}) {
    IcpConfig config;
    config.mode = mode;
    Icp icp(config);
    icp.set_model(world_points(p.model));
    EXPECT_EQ(icp.model_size(), p.model.size());
    const IcpResult r = icp.align(world_points(p.reading), sel, guess, {}, kPivot);
    const Eigen::Isometry3d err = p.truth.inverse() * r.transform;
    SCOPED_TRACE(mode == IcpMode::kPlain ? "plain" : "modified");
    EXPECT_TRUE(r.converged);
    EXPECT_LT(err.translation().norm(), 0.01);
    EXPECT_LT(angle_of(err), 0.1 * kDeg);
    EXPECT_LT(r.rmse_m, 0.05);  // 1 deg sampling: ~9 cm point spacing at 5 m
    EXPECT_GT(r.correspondences, sel.size() / 2);
    EXPECT_EQ(r.used, sel.size());
  }
}

TEST(Icp, TheOdometryGatesShutOutAPersonTheModelDoesNotHave) {
  Pair p = room_pair();
  // A person-sized column of points 1.5 m in front of the reading's scanner (0.3..1.8 m above
  // the floor), not in the model: far from every surface, so the gates drop it.
  for (int i = 0; i < 2000; ++i) {
    CloudPoint q;
    q.world = Eigen::Vector3f(1.5f, 0.2f * float(i % 10) / 10.0f, 0.3f + 1.5f * float(i) / 2000.0f);
    q.intensity = 0.3f;  // as bright as the walls: the geometric gates must catch it
    p.reading.push(q);
  }
  const Eigen::Isometry3d guess = p.truth * planar(0.05, 0.05, 1.0 * kDeg);
  Icp icp;
  icp.set_model(world_points(p.model));
  const PointsView all = world_points(p.reading);
  PointsView without_person = all;
  without_person.size -= 2000;  // the person's points were appended last
  const IcpResult base = icp.align(without_person, {}, guess, {}, kPivot);
  const IcpResult r = icp.align(all, {}, guess, {}, kPivot);
  const Eigen::Isometry3d err = p.truth.inverse() * r.transform;
  EXPECT_TRUE(r.converged);
  EXPECT_LT(err.translation().norm(), 0.01);
  EXPECT_LT(angle_of(err), 0.1 * kDeg);
  // Nearly all the person's points are among the rejected, none among the pairs.
  const std::size_t rejected = r.rejected_region + r.rejected_size + r.rejected_direction;
  const std::size_t rejected_base =
      base.rejected_region + base.rejected_size + base.rejected_direction;
  EXPECT_GE(rejected, rejected_base + 1800u);
  EXPECT_LE(r.correspondences, base.correspondences + 100u);
}

// The slab scene below, sampled every 4 cm: a face of the slab at face_x, the wall running
// north of it and the floor west or east of it; `noise_m` of Gaussian noise on every coordinate.
// With `scanned`, organised as a scan (each surface its own lines, the samples its beams) and with
// a recess in the north wall whose west-facing end at x = 3 both scanners see.
Cloud slab_scene(double face_x, bool west, double noise_m = 0.0, std::uint32_t seed = 1,
                 bool scanned = false) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, float(noise_m));
  Cloud c;
  std::uint32_t line = 0;
  std::uint16_t beam = 0;
  auto add = [&](double x, double y, double z) {
    CloudPoint q;
    q.world = Eigen::Vector3f(float(x), float(y), float(z));
    if (noise_m > 0.0) q.world += Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
    q.intensity = 0.3f;
    if (scanned) {
      q.line = line;
      q.beam = beam++;
    }
    c.push(q);
  };
  const auto next_line = [&] {
    ++line;
    beam = 0;
  };
  for (double a = -1.5; a <= 1.5; a += 0.04, next_line())
    for (double z = 0.05; z <= 2.0; z += 0.04) add(face_x, a, z);  // the slab's face
  line += 2;                                                       // not neighbours
  for (double x = -3.0; x <= 3.0; x += 0.04, next_line())
    for (double z = 0.05; z <= 2.0; z += 0.04) add(x, 2.0, z);  // the wall to the north
  line += 2;
  for (double x = 0.1; x <= 3.0; x += 0.04, next_line())
    for (double y = -1.5; y <= 1.9; y += 0.04) add(west ? -x : face_x + x, y, 0.0);  // floor
  line += 2;
  if (scanned)
    for (double y = 1.6; y <= 2.0; y += 0.04, next_line())
      for (double z = 0.05; z <= 2.0; z += 0.04) add(3.0, y, z);
  return c;
}

// A 12 cm thick wall between two rooms: the model's scanner saw its west face, the reading's its
// east face; both saw the wall running north of them and the floor. The two faces pair up and
// pull the reading 12 cm west unless the gate knows which side each scanner stood on; with the
// scanners' positions it rejects those pairs and the fit stays where the shared surfaces hold it.
TEST(Icp, TheSameSideGateKeepsAWallsTwoFacesApart) {
  const Cloud model = slab_scene(0.0, true), reading = slab_scene(0.12, false);
  const std::vector<Eigen::Vector3f> model_views(model.size(), Eigen::Vector3f(-2.0f, 0, 1)),
      reading_views(reading.size(), Eigen::Vector3f(2.12f, 0, 1));
  const Eigen::Isometry3d guess = planar(0.0, 0.02, 0.0);  // truth: identity
  Icp gated;
  gated.set_model(world_points(model), {}, model_views);
  const IcpResult r = gated.align(world_points(reading), {}, guess, {}, kPivot, reading_views);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(std::abs(r.transform.translation().x()), 0.01) << r.transform.translation().transpose();
  EXPECT_LT(std::abs(r.transform.translation().y()), 0.01) << r.transform.translation().transpose();
  // In the first iteration the gate refuses the east face's ~3,700 points (later the size gate,
  // shrunk to the shared surfaces' residuals, gets to them first).
  Icp first({.max_iterations = 1});
  first.set_model(world_points(model), {}, model_views);
  EXPECT_GT(first.align(world_points(reading), {}, guess, {}, kPivot, reading_views).rejected_side,
            3000u);
  // Without the scanners' positions: pulled through the wall.
  Icp blind;
  blind.set_model(world_points(model));
  const IcpResult b = blind.align(world_points(reading), {}, guess, {}, kPivot);
  EXPECT_EQ(b.rejected_side, 0u);
  EXPECT_LT(b.transform.translation().x(), -0.04) << b.transform.translation().transpose();
}

// The same wall scanned, with 1 cm of noise on every point, sampled every 4 cm: a 5 x 5 window of
// lines and beams is 5.7 cm RMS along the surface against the noise's 1 cm across it
// (lambda_min / lambda_mid about 0.03, as at 0.5 deg some 3-4 m from the scanner; nearer, where
// the office's doorway scans were, the ratio is larger still). The ratio alone (0.02) refuses
// most windows: the faces had no normals, passed the same-side gate unchecked and pulled the fit
// through. As thin as the noise and clearly wider than thick, they have them.
TEST(Icp, NoisyPlanesHaveNormalsForTheSameSideGate) {
  const Cloud model = slab_scene(0.0, true, 0.01, 1, true),
              reading = slab_scene(0.12, false, 0.01, 2, true);
  const std::vector<Eigen::Vector3f> model_views(model.size(), Eigen::Vector3f(-2.0f, 0, 1)),
      reading_views(reading.size(), Eigen::Vector3f(2.12f, 0, 1));
  const Eigen::Isometry3d guess = planar(0.0, 0.02, 0.0);  // truth: identity
  const auto fit = [&](IcpConfig config) {
    config.intensity_epsilon = -1.0;  // the synthetic echoes ignore the incidence
    Icp icp(config);
    icp.set_model(world_points(model), {}, model_views);
    return icp.align(world_points(reading), {}, guess, {}, kPivot, reading_views);
  };
  const IcpResult r = fit({});
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.transform.translation().head<2>().norm(), 0.01)
      << r.transform.translation().transpose();
  // The thickness ratio alone, pairing points without a side: pulled through the wall (the
  // niche's end holds it, less strongly).
  const IcpResult ratio_only = fit({.plane_noise_m = 0.0, .unknown_side_unpaired = false});
  EXPECT_LT(ratio_only.transform.translation().x(), -0.04)
      << ratio_only.transform.translation().transpose();
  // Not where the scanners see a point without a side from opposite half-spaces.
  const IcpResult ratio_held = fit({.plane_noise_m = 0.0});
  EXPECT_LT(ratio_held.transform.translation().head<2>().norm(), 0.01)
      << ratio_held.transform.translation().transpose();
  EXPECT_GT(ratio_held.rejected_side, ratio_only.rejected_side);
}

// With the scanners' positions the intensity gate compares reflectivities: a wall (reflectivity
// 0.6, echo 0.6 cos(incidence)) seen square-on by the model's scanner and obliquely by the
// reading's echoes up to 0.3 less in the reading; the raw gate (0.15) refuses those pairs, the
// normalised one keeps them.
TEST(Icp, TheIntensityGateComparesReflectivitiesWhenTheScannersAreKnown) {
  auto wall = [](const Eigen::Vector3f& scanner) {
    Cloud c;
    for (double y = -2.0; y <= 2.0; y += 0.04)
      for (double z = 0.05; z <= 2.0; z += 0.04) {
        CloudPoint q;
        q.world = Eigen::Vector3f(0.0f, float(y), float(z));
        const Eigen::Vector3f to = (scanner - q.world).normalized();
        q.intensity = 0.6f * std::abs(to.x());
        c.push(q);
      }
    return c;
  };
  const Eigen::Vector3f a(-3.0f, 0.0f, 1.0f), b(-1.0f, 2.0f, 1.0f);
  const Cloud model = wall(a), reading = wall(b);
  const std::vector<Eigen::Vector3f> model_views(model.size(), a), reading_views(reading.size(), b);
  Icp one({.max_iterations = 1});
  one.set_model(world_points(model), {}, model_views);
  const IcpResult seen = one.align(world_points(reading), {}, Eigen::Isometry3d::Identity(), {},
                                   kPivot, reading_views);
  EXPECT_LT(seen.rejected_intensity, reading.size() / 20);
  Icp raw({.max_iterations = 1});
  raw.set_model(world_points(model));
  const IcpResult blind =
      raw.align(world_points(reading), {}, Eigen::Isometry3d::Identity(), {}, kPivot);
  EXPECT_GT(blind.rejected_intensity, reading.size() / 4);
}

TEST(Icp, TheIntensityGateRejectsPairsOfDifferentReflectivity) {
  Pair p = room_pair();
  Icp icp;
  icp.set_model(world_points(p.model));
  const Eigen::Isometry3d guess = p.truth * planar(0.03, 0.0, 0.5 * kDeg);
  const IcpResult same = icp.align(world_points(p.reading), {}, guess, {}, kPivot);
  // Only pairs across the table's edges differ.
  EXPECT_LT(same.rejected_intensity, same.correspondences / 20);
  // The reading's walls turn bright: every wall pair now differs by 0.5 > epsilon; only the
  // table's pairs remain.
  for (float& i : p.reading.intensity) i = 0.8f;
  const IcpResult bright = icp.align(world_points(p.reading), {}, guess, {}, kPivot);
  EXPECT_GT(bright.rejected_intensity, same.correspondences / 2);
  EXPECT_LT(bright.correspondences, same.correspondences / 2);
  // Without intensities on the reading side the gate is off.
  const IcpResult none = icp.align(world_points(p.reading, false), {}, guess, {}, kPivot);
  EXPECT_EQ(none.rejected_intensity, 0u);
}

TEST(Icp, TheDirectionGateHoldsAPlanarRobotOnItsPlane) {
  // The reading's floor is 20 cm lower than the model's (a mis-calibrated mount): plain ICP
  // follows it; the modified one, told the robot is level (2 cm vertical, 0.2 deg tilt bounds),
  // rejects the vertical error vectors (the walls still match) and stays on its plane.
  Pair p = room_pair();
  for (float& z : p.reading.z) z -= 0.20f;
  Eigen::Isometry3d truth_shifted = p.truth;
  truth_shifted.translation().z() += 0.20;
  Icp modified({.noise_m = 0.01});  // the scans' range noise
  modified.set_model(world_points(p.model));
  const OdometryBounds level{.vertical_m = 0.02, .tilt_rad = 0.2 * kDeg};
  const IcpResult r = modified.align(world_points(p.reading), {}, p.truth, level, kPivot);
  EXPECT_GT(r.rejected_direction + r.rejected_region + r.rejected_size, 10000u);
  EXPECT_LT(std::abs(r.transform.translation().z() - p.truth.translation().z()), 0.02);
  Icp plain({.mode = IcpMode::kPlain});
  plain.set_model(world_points(p.model));
  const IcpResult q = plain.align(world_points(p.reading), {}, p.truth, {}, kPivot);
  EXPECT_LT((q.transform.translation() - truth_shifted.translation()).norm(), 0.01);
}

TEST(Icp, FailsCleanlyWithoutAModelOrCorrespondences) {
  const Pair p = room_pair();
  Icp icp;
  const IcpResult none = icp.align(world_points(p.reading), {}, p.truth);
  EXPECT_FALSE(none.converged);
  EXPECT_TRUE(none.transform.isApprox(p.truth));
  icp.set_model(world_points(p.model));
  // A guess 20 m off: nothing inside the bounds' region.
  const Eigen::Isometry3d far = planar(20.0, 0.0, 0.0) * p.truth;
  const IcpResult lost = icp.align(world_points(p.reading), {}, far, {}, kPivot);
  EXPECT_FALSE(lost.converged);
  EXPECT_LT(lost.correspondences, 20u);
}

}  // namespace
}  // namespace yawscan::core::registration
