// The LMS beam model: range noise of the configured sigma, determinism per seed, no return past
// the range or from dark surfaces, intensity falling with incidence and range, mixed pixels at
// an edge (and none away from it).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <vector>

#include "yawscan/sim/world/beam_model.hpp"

namespace yawscan::sim::world {
namespace {

using Eigen::Vector3d;

// A wide wall facing the origin at x = distance (its near face), of the given reflectivity.
World wall_at(double distance, double reflectivity) {
  World w;
  w.materials.push_back({"default", 0.5});
  w.materials.push_back({"surface", reflectivity});
  w.walls.push_back(
      Wall{{{distance + 0.05, -200}, {distance + 0.05, 200}}, 60.0, 0.1, -30.0, 1, {}});
  return w;
}

TEST(BeamModel, RangeNoiseHasTheConfiguredSigma) {
  const RayCaster caster(wall_at(5.0, 0.8));
  for (const double sigma : {0.010, 0.030}) {
    BeamModelConfig cfg;
    cfg.range_sigma_m = sigma;
    BeamModel model(cfg, 42);
    double sum = 0.0;
    double sum2 = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const auto r = model.measure(caster, {0, 0, 1}, {1, 0, 0}, 0.0);
      ASSERT_TRUE(r.has_value());
      EXPECT_FALSE(r->mixed);
      sum += r->range_m;
      sum2 += r->range_m * r->range_m;
    }
    const double mean = sum / n;
    const double sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_NEAR(mean, 5.0, 4.0 * sigma / std::sqrt(n));
    EXPECT_NEAR(sd, sigma, 0.1 * sigma);
  }
}

TEST(BeamModel, SameSeedSameReturnsOtherSeedOthers) {
  const RayCaster caster(wall_at(5.0, 0.8));
  const auto run = [&](std::uint32_t seed) {
    BeamModel model(BeamModelConfig{}, seed);
    std::vector<double> out;
    for (int i = 0; i < 200; ++i) {
      const double a = (i - 100) * 0.005;
      const auto r = model.measure(caster, {0, 0, 1}, {std::cos(a), std::sin(a), 0}, 0.0);
      out.push_back(r ? r->range_m : -1.0);
    }
    return out;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

TEST(BeamModel, NoReturnPastMaxRange) {
  BeamModelConfig cfg;
  cfg.max_range_m = 80.0;
  BeamModel model(cfg, 1);
  const RayCaster near(wall_at(70.0, 1.0));
  const RayCaster far(wall_at(85.0, 1.0));
  EXPECT_TRUE(model.measure(near, {0, 0, 1}, {1, 0, 0}, 0.0).has_value());
  EXPECT_FALSE(model.measure(far, {0, 0, 1}, {1, 0, 0}, 0.0).has_value());
}

TEST(BeamModel, DarkSurfacesReturnNothingAndTheThresholdGrowsWithRange) {
  BeamModel model(BeamModelConfig{}, 1);
  const auto returns = [&](double distance, double reflectivity) {
    const RayCaster caster(wall_at(distance, reflectivity));
    return model.measure(caster, {0, 0, 1}, {1, 0, 0}, 0.0).has_value();
  };
  EXPECT_FALSE(returns(2.0, 0.015));  // below 2 %
  EXPECT_TRUE(returns(2.0, 0.03));
  EXPECT_TRUE(returns(13.0, 0.03));
  EXPECT_FALSE(returns(30.0, 0.09));  // the LMS 291's 10 % at 30 m
  EXPECT_TRUE(returns(30.0, 0.11));
  // Incidence counts: 3 % seen at 60 degrees is 1.5 %.
  const RayCaster caster(wall_at(2.0, 0.03));
  const double a = std::numbers::pi / 3;
  EXPECT_FALSE(model.measure(caster, {0, 0, 1}, {std::cos(a), std::sin(a), 0}, 0.0).has_value());
}

TEST(BeamModel, IntensityFallsWithIncidenceAndRange) {
  BeamModelConfig cfg;
  cfg.mixed_pixels = false;
  BeamModel model(cfg, 3);
  const RayCaster caster(wall_at(3.0, 0.8));
  double previous = 2.0;
  for (const double deg : {0.0, 20.0, 40.0, 60.0, 75.0}) {
    const double a = deg * std::numbers::pi / 180;
    const auto r = model.measure(caster, {0, 0, 1}, {std::cos(a), std::sin(a), 0}, 0.0);
    ASSERT_TRUE(r.has_value()) << deg;
    EXPECT_NEAR(r->intensity, 0.8 * std::cos(a), 1e-9) << deg;  // 3 m: inside the reference
    EXPECT_LT(r->intensity, previous);
    previous = r->intensity;
  }
  const RayCaster far(wall_at(26.8, 0.8));  // twice the reference range: a quarter
  const auto r = model.measure(far, {0, 0, 1}, {1, 0, 0}, 0.0);
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->intensity, 0.8 / 4, 1e-3);
}

// A box edge 3 m out in front of a wall at 6 m.
World edge_world() {
  World w = wall_at(6.0, 0.8);
  w.boxes.push_back(Box{{3.25, -1.0, 0.0}, {0.5, 2.0, 2.0}, 0.0, 1});  // y from -2 to 0
  return w;
}

TEST(BeamModel, MixedPixelsAppearAtAnEdgeOnly) {
  const RayCaster caster(edge_world());
  BeamModel model(BeamModelConfig{}, 5);
  int mixed = 0;
  int between = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    // Aimed at the box's edge (y = 0 at x = 3): the footprint straddles it.
    const auto r = model.measure(caster, {0, 0, 1}, {1, 0, 0}, 0.0);
    ASSERT_TRUE(r.has_value());
    if (!r->mixed) {
      EXPECT_TRUE(std::abs(r->range_m - 3.0) < 0.06 || std::abs(r->range_m - 6.0) < 0.06);
      continue;
    }
    ++mixed;
    if (r->range_m > 3.0 + 0.05 && r->range_m < 6.0 - 0.05) ++between;
  }
  EXPECT_NEAR(mixed, n / 2, n / 10);  // mixed_probability 0.5
  EXPECT_GT(between, mixed * 9 / 10);
  // A few centimetres to either side the footprint sees one surface: never mixed.
  for (const double y : {-0.05, 0.05}) {
    for (int i = 0; i < 500; ++i) {
      const auto r = model.measure(caster, {0, y, 1}, {1, 0, 0}, 0.0);
      ASSERT_TRUE(r.has_value());
      EXPECT_FALSE(r->mixed);
    }
  }
  // Switched off: never mixed at the edge either.
  BeamModelConfig off;
  off.mixed_pixels = false;
  BeamModel plain(off, 5);
  for (int i = 0; i < 500; ++i) {
    EXPECT_FALSE(plain.measure(caster, {0, 0, 1}, {1, 0, 0}, 0.0)->mixed);
  }
}

TEST(BeamModel, ReportsThePersonItHit) {
  World w = wall_at(6.0, 0.8);
  Person p;
  p.path = {{3, 0}};
  w.people.push_back(p);
  const RayCaster caster(w);
  BeamModel model(BeamModelConfig{}, 9);
  const auto r = model.measure(caster, {0, 0.1, 1}, {1, 0, 0}, 0.0);
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->dynamic);
  EXPECT_EQ(r->object, object_id(ObjectKind::kPerson, 0));
}

}  // namespace
}  // namespace yawscan::sim::world
