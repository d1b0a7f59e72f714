// The ray caster against analytic answers: a wall plane, an oriented box (faces, grazing rays,
// from inside), vertical and horizontal cylinders (tangents, from inside, caps), a door and a
// window, floor steps, a walking person; and the BVH against a brute-force loop.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

#include "yawscan/sim/world/ray_caster.hpp"

namespace yawscan::sim::world {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

World empty_world() {
  World w;
  w.name = "test";
  w.materials.push_back({"default", 0.5});
  return w;
}

Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vector3d(n(rng), n(rng), n(rng)).normalized();
}

TEST(RayCaster, WallPlaneAtKnownDistanceFromManyOriginsAndAngles) {
  World w = empty_world();
  w.materials.push_back({"white", 0.8});
  w.walls.push_back(Wall{{{5, -30}, {5, 30}}, 3.0, 0.2, 0.0, 1, {}});
  const RayCaster caster(w);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 5000; ++i) {
    const bool front = i % 2 == 0;
    const Vector3d o(front ? u(rng) * 4.5 : 5.5 + u(rng) * 4.5, (u(rng) - 0.5) * 10,
                     0.2 + u(rng) * 2.6);
    Vector3d d = random_unit(rng);
    d.x() = (front ? 1.0 : -1.0) * std::abs(d.x());
    const double plane = front ? 4.9 : 5.1;
    const double t = (plane - o.x()) / d.x();
    const Vector3d p = o + t * d;
    if (p.z() < 0.01 || p.z() > 2.99 || std::abs(p.y()) > 29.0 || t > 70.0) continue;
    const auto hit = caster.cast(o, d, 80.0, 0.0);
    ASSERT_TRUE(hit.has_value());
    EXPECT_NEAR(hit->range_m, t, 1e-9 * std::max(1.0, t));
    EXPECT_LT((hit->point - p).norm(), 1e-8);
    EXPECT_NEAR(hit->normal.x(), front ? -1.0 : 1.0, 1e-12);
    EXPECT_DOUBLE_EQ(hit->reflectivity, 0.8);
    EXPECT_EQ(hit->object, object_id(ObjectKind::kWall, 0));
    EXPECT_FALSE(hit->dynamic);
    ++hits;
  }
  EXPECT_GT(hits, 1000);
}

TEST(RayCaster, NothingBeyondMaxRange) {
  World w = empty_world();
  w.walls.push_back(Wall{{{5, -3}, {5, 3}}, 3.0, 0.2, 0.0, 0, {}});
  const RayCaster caster(w);
  EXPECT_TRUE(caster.cast({0, 0, 1}, {1, 0, 0}, 4.95, 0.0).has_value());
  EXPECT_FALSE(caster.cast({0, 0, 1}, {1, 0, 0}, 4.89, 0.0).has_value());
}

// The oriented box in its own frame: entry (from outside) or exit (from inside) distance.
struct LocalBox {
  Vector3d centre;
  Vector3d half;
  Eigen::Matrix3d rot;
  std::optional<double> distance(const Vector3d& o_world, const Vector3d& d_world) const {
    const Vector3d o = rot.transpose() * (o_world - centre);
    const Vector3d d = rot.transpose() * d_world;
    double t0 = -1e300;
    double t1 = 1e300;
    for (int k = 0; k < 3; ++k) {
      if (d[k] == 0.0) {
        if (std::abs(o[k]) > half[k]) return std::nullopt;
        continue;
      }
      double a = (-half[k] - o[k]) / d[k];
      double b = (half[k] - o[k]) / d[k];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
    }
    if (t0 > t1 || t1 <= 0.0) return std::nullopt;
    return t0 > 0.0 ? t0 : t1;
  }
};

TEST(RayCaster, OrientedBoxFacesGrazingRaysAndInsideOut) {
  World w = empty_world();
  const Box box{{2, 3, 3.0}, {1.0, 2.0, 0.5}, 0.5, 0};  // floating: the ground stays apart
  w.boxes.push_back(box);
  const RayCaster caster(w);
  const LocalBox local{
      {2, 3, 3.25}, {0.5, 1.0, 0.25}, Eigen::AngleAxisd(0.5, Vector3d::UnitZ()).toRotationMatrix()};
  const std::uint32_t id = object_id(ObjectKind::kBox, 0);

  // Each face head-on from 2 m out.
  for (int axis = 0; axis < 3; ++axis) {
    for (const double sign : {-1.0, 1.0}) {
      const Vector3d n = local.rot.col(axis) * sign;
      const Vector3d o = local.centre + n * (local.half[axis] + 2.0);
      const auto hit = caster.cast(o, -n, 10.0, 0.0);
      ASSERT_TRUE(hit.has_value()) << axis << " " << sign;
      EXPECT_NEAR(hit->range_m, 2.0, 1e-12);
      EXPECT_LT((hit->normal - n).norm(), 1e-12);
      EXPECT_EQ(hit->object, id);
    }
  }

  // Random rays from outside and from inside against the slab answer.
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int outside_hits = 0;
  for (int i = 0; i < 4000; ++i) {
    const bool inside = i % 4 == 0;
    // Outside: within 4 m sideways and 1.2 m up or down, never under the ground plane.
    const Vector3d o =
        inside
            ? Vector3d(local.centre +
                       local.rot * local.half.cwiseProduct(Vector3d(u(rng), u(rng), u(rng)) * 0.99))
            : Vector3d(local.centre + Vector3d(u(rng) * 4.0, u(rng) * 4.0, u(rng) * 1.2));
    const Vector3d d =
        inside ? random_unit(rng)
               : Vector3d((local.centre - o).normalized() + random_unit(rng) * 0.4).normalized();
    const auto expected = local.distance(o, d);
    const auto hit = caster.cast(o, d, 20.0, 0.0);
    const bool hit_box = hit && hit->object == id;
    ASSERT_EQ(hit_box, expected.has_value()) << o.transpose() << " / " << d.transpose();
    if (!expected) continue;
    EXPECT_NEAR(hit->range_m, *expected, 1e-9);
    EXPECT_LE(hit->normal.dot(d), 0.0);  // facing the ray, also from inside
    outside_hits += inside ? 0 : 1;
  }
  EXPECT_GT(outside_hits, 500);

  // Grazing: just under the top face a ray along it goes through the box, just above it misses.
  const Vector3d along = local.rot.col(0);
  const Vector3d top_point = local.centre + local.rot.col(2) * local.half.z();
  for (const double dz : {-1e-6, 1e-6}) {
    const Vector3d o = top_point - along * 3.0 + Vector3d(0, 0, dz);
    const auto hit = caster.cast(o, along, 10.0, 0.0);
    EXPECT_EQ(hit.has_value(), dz < 0) << dz;
    if (hit) {
      EXPECT_NEAR(hit->range_m, 3.0 - local.half.x(), 1e-9);
    }
  }
  // A shallow ray (1 degree) down onto the top face lands where the plane says.
  const Vector3d shallow = (along * std::cos(std::numbers::pi / 180) -
                            Vector3d::UnitZ() * std::sin(std::numbers::pi / 180))
                               .normalized();
  const Vector3d o = top_point - shallow * (0.005 / std::sin(std::numbers::pi / 180));
  const auto hit = caster.cast(o, shallow, 10.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->range_m, 0.005 / std::sin(std::numbers::pi / 180), 1e-9);
  EXPECT_NEAR(hit->normal.z(), 1.0, 1e-12);
}

// Distance along a unit ray to an infinite cylinder (axis through c along a); nullopt: misses.
std::optional<double> cylinder_distance(const Vector3d& c, const Vector3d& a, double r,
                                        const Vector3d& o, const Vector3d& d) {
  const Vector3d w = (o - c) - (o - c).dot(a) * a;
  const Vector3d dp = d - d.dot(a) * a;
  const double A = dp.squaredNorm();
  const double B = w.dot(dp);
  const double C = w.squaredNorm() - r * r;
  const double disc = B * B - A * C;
  if (A == 0.0 || disc < 0.0) return std::nullopt;
  const double t0 = (-B - std::sqrt(disc)) / A;
  const double t1 = (-B + std::sqrt(disc)) / A;
  if (t0 > 0.0) return t0;
  if (t1 > 0.0) return t1;
  return std::nullopt;
}

TEST(RayCaster, VerticalCylinderFromOutsideTangentAndInside) {
  World w = empty_world();
  w.cylinders.push_back(Cylinder{{3, 0, 0}, {0, 0, 1}, 3.0, 0.3, 0});
  const RayCaster caster(w);
  const std::uint32_t id = object_id(ObjectKind::kCylinder, 0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const double a = u(rng) * 2 * std::numbers::pi;
    const Vector3d o(3 + std::cos(a) * (0.5 + 3 * u(rng)), std::sin(a) * (0.5 + 3 * u(rng)),
                     0.5 + 2 * u(rng));
    const double b = u(rng) * 2 * std::numbers::pi;
    const Vector3d d(std::cos(b), std::sin(b), 0.0);  // horizontal: caps and ground stay out
    const auto expected = cylinder_distance({3, 0, 0}, {0, 0, 1}, 0.3, o, d);
    const auto hit = caster.cast(o, d, 20.0, 0.0);
    ASSERT_EQ(hit.has_value(), expected.has_value());
    if (!hit) continue;
    EXPECT_EQ(hit->object, id);
    EXPECT_NEAR(hit->range_m, *expected, 1e-9);
    EXPECT_NEAR(std::hypot(hit->point.x() - 3, hit->point.y()), 0.3, 1e-9);
    ++hits;
  }
  EXPECT_GT(hits, 100);

  // Tangent rays: 1 um inside the radius they hit at the tangent point, 1 um outside they miss.
  const auto inside = caster.cast({0, 0.3 - 1e-6, 1}, {1, 0, 0}, 10.0, 0.0);
  ASSERT_TRUE(inside.has_value());
  EXPECT_NEAR(inside->range_m, 3.0, 1e-3);
  EXPECT_FALSE(caster.cast({0, 0.3 + 1e-6, 1}, {1, 0, 0}, 10.0, 0.0).has_value());

  // From inside the pillar: the inner surface, normal towards the axis.
  for (int i = 0; i < 200; ++i) {
    const Vector3d o(3.1, -0.05, 1.0);
    const double b = u(rng) * 2 * std::numbers::pi;
    const Vector3d d(std::cos(b), std::sin(b), 0.0);
    const auto hit = caster.cast(o, d, 10.0, 0.0);
    ASSERT_TRUE(hit.has_value());
    EXPECT_NEAR(hit->range_m, *cylinder_distance({3, 0, 0}, {0, 0, 1}, 0.3, o, d), 1e-9);
    EXPECT_LE(hit->normal.dot(d), 0.0);
  }
  // Straight down from above: the top cap.
  const auto cap = caster.cast({3.1, 0.1, 5}, {0, 0, -1}, 10.0, 0.0);
  ASSERT_TRUE(cap.has_value());
  EXPECT_NEAR(cap->range_m, 2.0, 1e-12);
  EXPECT_NEAR(cap->normal.z(), 1.0, 1e-12);
}

TEST(RayCaster, HorizontalPipeFromBelowAlongAndInside) {
  World w = empty_world();
  const Vector3d start(0, 2, 2.5);
  const Vector3d axis(1, 0, 0);
  w.cylinders.push_back(Cylinder{start, axis, 6.0, 0.1, 0});
  const RayCaster caster(w);
  // Straight up from under it.
  const auto up = caster.cast({3, 2, 1}, {0, 0, 1}, 10.0, 0.0);
  ASSERT_TRUE(up.has_value());
  EXPECT_NEAR(up->range_m, 1.4, 1e-12);
  EXPECT_NEAR(up->normal.z(), -1.0, 1e-12);
  // Random upward rays across it against the analytic circle in (y, z).
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vector3d o(0.5 + 5 * u(rng), 2 + (u(rng) - 0.5) * 3, 1.0);
    const Vector3d d = Vector3d((u(rng) - 0.5) * 0.2, (u(rng) - 0.5), 1.0).normalized();
    const auto expected = cylinder_distance(start, axis, 0.1, o, d);
    const auto hit = caster.cast(o, d, 10.0, 0.0);
    bool in_length = false;
    if (expected) {
      const double x = (o + *expected * d).x();
      in_length = x >= 0.0 && x <= 6.0;
    }
    if (!in_length) {
      EXPECT_FALSE(hit.has_value());
      continue;
    }
    ASSERT_TRUE(hit.has_value());
    EXPECT_NEAR(hit->range_m, *expected, 1e-9);
    ++hits;
  }
  EXPECT_GT(hits, 100);
  // Along the axis onto its end cap; from inside along the axis onto the far cap.
  const auto end = caster.cast({-1, 2.05, 2.5}, {1, 0, 0}, 10.0, 0.0);
  ASSERT_TRUE(end.has_value());
  EXPECT_NEAR(end->range_m, 1.0, 1e-12);
  EXPECT_NEAR(end->normal.x(), -1.0, 1e-12);
  const auto through = caster.cast({1, 2, 2.5}, {1, 0, 0}, 10.0, 0.0);
  ASSERT_TRUE(through.has_value());
  EXPECT_NEAR(through->range_m, 5.0, 1e-12);
  EXPECT_NEAR(through->normal.x(), -1.0, 1e-12);  // the inside of the cap, facing the ray
  // Tangent from the side, just below and just clear of the bottom.
  EXPECT_TRUE(caster.cast({3, 0, 2.4 + 1e-6}, {0, 1, 0}, 10.0, 0.0).has_value());
  EXPECT_FALSE(caster.cast({3, 0, 2.4 - 1e-6}, {0, 1, 0}, 10.0, 0.0).has_value());
}

TEST(RayCaster, RaysPassThroughADoorAndAWindowAndHitBesideThem) {
  World w = empty_world();
  Wall wall{{{5, -5}, {5, 5}}, 2.5, 0.1, 0.0, 0, {}};
  wall.openings.push_back(Opening{4.5, 1.0, 0.0, 2.0});  // door, y in (-0.5, 0.5)
  wall.openings.push_back(Opening{7.0, 1.5, 1.0, 2.0});  // window, y in (2, 3.5), z in (1, 2)
  w.walls.push_back(wall);
  const RayCaster caster(w);
  for (double y = -0.45; y <= 0.45; y += 0.05) {
    for (const double z : {0.05, 1.0, 1.95}) {
      EXPECT_FALSE(caster.cast({0, y, z}, {1, 0, 0}, 20.0, 0.0).has_value()) << y << " " << z;
    }
  }
  for (const double y : {-4.9, -2.0, -0.55, 0.55, 1.5}) {
    const auto hit = caster.cast({0, y, 1.0}, {1, 0, 0}, 20.0, 0.0);
    ASSERT_TRUE(hit.has_value()) << y;
    EXPECT_NEAR(hit->range_m, 4.95, 1e-12);
  }
  const auto lintel = caster.cast({0, 0, 2.2}, {1, 0, 0}, 20.0, 0.0);
  ASSERT_TRUE(lintel.has_value());
  EXPECT_NEAR(lintel->range_m, 4.95, 1e-12);
  EXPECT_FALSE(caster.cast({0, 2.75, 1.5}, {1, 0, 0}, 20.0, 0.0).has_value());  // window
  EXPECT_TRUE(caster.cast({0, 2.75, 0.5}, {1, 0, 0}, 20.0, 0.0).has_value());   // under it
  EXPECT_TRUE(caster.cast({0, 2.75, 2.2}, {1, 0, 0}, 20.0, 0.0).has_value());   // over it
  // The reveals: standing in the door, the jamb to the side and the lintel's underside above.
  const auto jamb = caster.cast({5, 0, 1}, {0, 1, 0}, 20.0, 0.0);
  ASSERT_TRUE(jamb.has_value());
  EXPECT_NEAR(jamb->range_m, 0.5, 1e-12);
  EXPECT_NEAR(jamb->normal.y(), -1.0, 1e-12);
  const auto head = caster.cast({5, 0, 1}, {0, 0, 1}, 20.0, 0.0);
  ASSERT_TRUE(head.has_value());
  EXPECT_NEAR(head->range_m, 1.0, 1e-12);
  EXPECT_NEAR(head->normal.z(), -1.0, 1e-12);
  const auto sill = caster.cast({5, 2.75, 1.5}, {0, 0, -1}, 20.0, 0.0);
  ASSERT_TRUE(sill.has_value());
  EXPECT_NEAR(sill->range_m, 0.5, 1e-12);
}

TEST(RayCaster, FloorStepFacesBetweenRegions) {
  World w = empty_world();
  w.floors.push_back(FloorRegion{{{0, 0}, {4, 0}, {4, 4}, {0, 4}}, 0.2, 0});
  w.floors.push_back(FloorRegion{{{4, 0}, {8, 0}, {8, 4}, {4, 4}}, 0.5, 0});
  w.floors.push_back(FloorRegion{{{1, 1}, {2, 1}, {2, 2}, {1, 2}}, 0.4, 0});  // later wins
  const RayCaster caster(w);
  // Onto the step up from the ground into region 0.
  const auto up0 = caster.cast({-1, 2, 0.1}, {1, 0, 0}, 20.0, 0.0);
  ASSERT_TRUE(up0.has_value());
  EXPECT_NEAR(up0->range_m, 1.0, 1e-12);
  EXPECT_EQ(up0->object, object_id(ObjectKind::kStep, 0));
  EXPECT_NEAR(up0->normal.x(), -1.0, 1e-12);
  // From region 0 onto the step up into region 1 (0.2 -> 0.5), above the raised square.
  const auto up1 = caster.cast({3, 3, 0.3}, {1, 0, 0}, 20.0, 0.0);
  ASSERT_TRUE(up1.has_value());
  EXPECT_NEAR(up1->range_m, 1.0, 1e-12);
  EXPECT_EQ(up1->object, object_id(ObjectKind::kStep, 1));
  // Region 1's far edge steps down to the ground: a ray at z 0.3 from outside hits it.
  const auto down = caster.cast({9, 2, 0.3}, {-1, 0, 0}, 20.0, 0.0);
  ASSERT_TRUE(down.has_value());
  EXPECT_NEAR(down->range_m, 1.0, 1e-12);
  // The raised square inside region 0: its edge from the side, its top from above.
  const auto square = caster.cast({0.5, 1.5, 0.3}, {1, 0, 0}, 20.0, 0.0);
  ASSERT_TRUE(square.has_value());
  EXPECT_NEAR(square->range_m, 0.5, 1e-12);
  EXPECT_EQ(square->object, object_id(ObjectKind::kStep, 2));
  // From above: each place at the height World::floor_z gives it.
  for (const auto& [xy, z] : {std::pair{Vector2d(1.5, 1.5), 0.4}, std::pair{Vector2d(3, 3), 0.2},
                              std::pair{Vector2d(6, 2), 0.5}, std::pair{Vector2d(-0.5, 2), 0.0}}) {
    const auto hit = caster.cast({xy.x(), xy.y(), 2.0}, {0, 0, -1}, 20.0, 0.0);
    ASSERT_TRUE(hit.has_value());
    EXPECT_NEAR(hit->range_m, 2.0 - z, 1e-12) << xy.transpose();
    EXPECT_DOUBLE_EQ(z, w.floor_z(xy));
  }
  // No face where region 0 meets the square's hidden part: a ray at 0.3 inside the square.
  const auto inner = caster.cast({1.2, 1.5, 0.45}, {1, 0, 0}, 0.7, 0.0);
  EXPECT_FALSE(inner.has_value());
}

TEST(RayCaster, CeilingCoversTheWorldNotBeyond) {
  World w = empty_world();
  w.walls.push_back(Wall{{{0, 0}, {10, 0}}, 3.0, 0.1, 0.0, 0, {}});
  w.start = Eigen::Vector3d(5, 2, 0);  // the world's contents reach y = 2
  w.ceiling_z_m = 3.0;
  const RayCaster caster(w);
  const auto hit = caster.cast({5, 1.5, 1}, {0, 0, 1}, 10.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->range_m, 2.0, 1e-12);
  EXPECT_EQ(hit->object, object_id(ObjectKind::kCeiling, 0));
  EXPECT_FALSE(caster.cast({5, 2.5, 1}, {0, 0, 1}, 10.0, 0.0).has_value());  // the sky
}

TEST(RayCaster, PersonMovesWithTime) {
  World w = empty_world();
  w.materials.push_back({"cloth", 0.3});
  Person p;
  p.path = {{0, 0}, {10, 0}};
  p.speed_m_s = 1.0;
  p.radius_m = 0.25;
  p.height_m = 1.75;
  p.loop = false;
  p.material = 1;
  w.people.push_back(p);
  const RayCaster caster(w);
  const Vector3d o(5, -5, 1);
  const Vector3d d(0, 1, 0);
  const auto at5 = caster.cast(o, d, 20.0, 5.0);
  ASSERT_TRUE(at5.has_value());
  EXPECT_NEAR(at5->range_m, 4.75, 1e-12);
  EXPECT_TRUE(at5->dynamic);
  EXPECT_EQ(at5->object, object_id(ObjectKind::kPerson, 0));
  EXPECT_DOUBLE_EQ(at5->reflectivity, 0.3);
  EXPECT_FALSE(caster.cast(o, d, 20.0, 2.0).has_value());
  // Back again at 15 s (10 m out, 5 m back).
  EXPECT_TRUE(caster.cast(o, d, 20.0, 15.0).has_value());
  // Off centre, analytically: at 5.1 s the person is at x = 5.1.
  const auto side = caster.cast(o, d, 20.0, 5.1);
  ASSERT_TRUE(side.has_value());
  EXPECT_NEAR(side->range_m, 5.0 - std::sqrt(0.25 * 0.25 - 0.1 * 0.1), 1e-9);
  // Over the head: nothing; from above onto the head.
  EXPECT_FALSE(caster.cast({5, -5, 1.8}, d, 20.0, 5.0).has_value());
  const auto head = caster.cast({5, 0, 3}, {0, 0, -1}, 20.0, 5.0);
  ASSERT_TRUE(head.has_value());
  EXPECT_NEAR(head->range_m, 1.25, 1e-12);
  // The same ray at a time the person is elsewhere reaches the ground.
  const auto ground = caster.cast({5, 0, 3}, {0, 0, -1}, 20.0, 0.0);
  ASSERT_TRUE(ground.has_value());
  EXPECT_NEAR(ground->range_m, 3.0, 1e-12);
  EXPECT_FALSE(ground->dynamic);
}

TEST(RayCaster, PersonStandsOnARaisedFloor) {
  World w = empty_world();
  w.floors.push_back(FloorRegion{{{-5, -5}, {5, -5}, {5, 5}, {-5, 5}}, 0.3, 0});
  Person p;
  p.path = {{0, 0}};
  w.people.push_back(p);
  const RayCaster caster(w);
  const auto head = caster.cast({0, 0, 3}, {0, 0, -1}, 20.0, 1.0);
  ASSERT_TRUE(head.has_value());
  EXPECT_NEAR(head->range_m, 3.0 - 0.3 - p.height_m, 1e-12);
}

World random_world(std::uint64_t seed) {
  World w = empty_world();
  w.materials.push_back({"grey", 0.3});
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 12; ++i) {
    Wall wall{{{u(rng) * 20, u(rng) * 20}, {u(rng) * 20, u(rng) * 20}, {u(rng) * 20, u(rng) * 20}},
              2 + u(rng),
              0.05 + 0.2 * u(rng),
              0.0,
              i % 2,
              {}};
    wall.openings.push_back(Opening{u(rng) * 5, 0.9, i % 3 == 0 ? 1.0 : 0.0, 2.0});
    w.walls.push_back(wall);
  }
  for (int i = 0; i < 60; ++i) {
    w.boxes.push_back(Box{{u(rng) * 20, u(rng) * 20, u(rng) * 0.8},
                          {0.1 + u(rng), 0.1 + u(rng), 0.1 + u(rng)},
                          u(rng) * 3,
                          i % 2});
  }
  for (int i = 0; i < 15; ++i) {
    const bool pillar = i % 2 == 0;
    Cylinder c;
    c.start = {u(rng) * 20, u(rng) * 20, pillar ? 0.0 : 2.0 + u(rng)};
    c.axis = pillar ? Vector3d(0, 0, 1) : Vector3d(u(rng) - 0.5, u(rng) - 0.5, 0.1).normalized();
    c.length_m = pillar ? 3.0 : 2 + 5 * u(rng);
    c.radius_m = 0.02 + 0.2 * u(rng);
    w.cylinders.push_back(c);
  }
  w.floors.push_back(FloorRegion{{{2, 2}, {9, 2}, {9, 8}, {2, 8}}, 0.15, 1});
  w.floors.push_back(FloorRegion{{{9, 2}, {15, 2}, {12, 9}}, -0.1, 0});
  w.ceiling_z_m = 3.2;
  for (int i = 0; i < 4; ++i) {
    Person p;
    p.path = {{u(rng) * 20, u(rng) * 20}, {u(rng) * 20, u(rng) * 20}, {u(rng) * 20, u(rng) * 20}};
    p.loop = i % 2 == 0;
    w.people.push_back(p);
  }
  return w;
}

TEST(RayCaster, BvhFindsExactlyWhatBruteForceFinds) {
  for (const std::uint64_t seed : {11u, 12u, 13u}) {
    const World w = random_world(seed);
    const RayCaster caster(w);
    ASSERT_GT(caster.triangle_count(), 800u);
    ASSERT_EQ(caster.cylinder_count(), 15u);
    std::mt19937_64 rng(seed + 100);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int hits = 0;
    for (int i = 0; i < 4000; ++i) {
      const Vector3d o(u(rng) * 20, u(rng) * 20, 0.1 + u(rng) * 2.9);
      const Vector3d d = random_unit(rng);
      const double t = u(rng) * 30;
      const double range = i % 5 == 0 ? 3.0 : 80.0;
      const auto fast = caster.cast(o, d, range, t);
      const auto slow = caster.cast_brute_force(o, d, range, t);
      ASSERT_EQ(fast.has_value(), slow.has_value()) << seed << " ray " << i;
      if (!fast) continue;
      ++hits;
      EXPECT_EQ(fast->range_m, slow->range_m) << seed << " ray " << i;
      EXPECT_EQ(fast->object, slow->object) << seed << " ray " << i;
      EXPECT_EQ(fast->point, slow->point);
      EXPECT_EQ(fast->dynamic, slow->dynamic);
    }
    EXPECT_GT(hits, 3000);
  }
}

TEST(RayCaster, ConcurrentCastsAgree) {
  const World w = random_world(21);
  const RayCaster caster(w);
  std::vector<Vector3d> origins, dirs;
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    origins.emplace_back(u(rng) * 20, u(rng) * 20, 1.0);
    dirs.push_back(random_unit(rng));
  }
  std::vector<double> serial(origins.size()), parallel(origins.size());
  for (std::size_t i = 0; i < origins.size(); ++i) {
    const auto h = caster.cast(origins[i], dirs[i], 80.0, 3.0);
    serial[i] = h ? h->range_m : -1.0;
  }
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < 4; ++k) {
    threads.emplace_back([&, k] {
      for (std::size_t i = k; i < origins.size(); i += 4) {
        const auto h = caster.cast(origins[i], dirs[i], 80.0, 3.0);
        parallel[i] = h ? h->range_m : -1.0;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(serial, parallel);
}

}  // namespace
}  // namespace yawscan::sim::world
