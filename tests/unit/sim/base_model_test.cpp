// BaseModel: the robot tilts over steps as its wheels roll across them; the odometry error model
// (wheel scale, turn slip, gyro bias and scale, bursts only at steps) shows in the sensors as
// documented and is recorded; everything repeats exactly with a seed.
#include "yawscan/sim/base_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

namespace yawscan::sim {
namespace {

constexpr double kDt = 0.001;

OdometryErrorConfig no_errors() {
  OdometryErrorConfig o;
  o.left_scale = o.right_scale = o.slip_per_rad_s = o.gyro_scale = 0.0;
  o.step_wheel_spin = o.step_body_drag = o.step_gyro_rad_per_m = 0.0;
  return o;
}

// A 10 cm step up at x = 2 (everything beyond is higher).
double step_at_2(double x, double /*y*/) { return x >= 2.0 ? 0.1 : 0.0; }

struct Driver {
  BaseModel& m;
  core::MonoTime t = core::mono_from_ns(5'000'000'000);
  void run(double seconds, double v, double w) {
    for (int i = 0; i < static_cast<int>(std::lround(seconds / kDt)); ++i) {
      t += std::chrono::milliseconds(1);
      m.step(t, kDt, v, w);
    }
  }
};

TEST(BaseModel, TiltsNoseUpWhileItsWheelsCrossAStepAndLevelsOnTop) {
  BaseSimConfig c;
  c.floor_z = step_at_2;
  c.odometry = no_errors();
  BaseModel m(c);
  Driver d{m};
  double min_pitch = 0.0, max_jump = 0.0, max_roll = 0.0, prev = 0.0;
  double first_tilt_x = 1e9, last_tilt_x = -1e9;
  for (int i = 0; i < 12000; ++i) {
    d.run(kDt, 0.3, 0.0);
    const BasePose& p = m.pose();
    min_pitch = std::min(min_pitch, p.pitch_rad);
    max_jump = std::max(max_jump, std::abs(p.pitch_rad - prev));
    max_roll = std::max(max_roll, std::abs(p.roll_rad));
    prev = p.pitch_rad;
    if (std::abs(p.pitch_rad) > 1e-6) {
      first_tilt_x = std::min(first_tilt_x, p.x_m);
      last_tilt_x = std::max(last_tilt_x, p.x_m);
    }
  }
  // Front axle on the step, rear on the floor: rise 0.1 m over the 0.5 m wheelbase.
  EXPECT_NEAR(min_pitch, -std::atan(0.1 / 0.5), 0.01);
  EXPECT_LT(max_jump, 0.01) << "the tilt must grow while the wheels roll over the edge";
  EXPECT_LT(max_roll, 1e-9);
  // Tilting starts when the front wheels touch the edge, ends when the rear ones are up.
  const double touch = std::sqrt(2 * 0.2 * 0.1 - 0.1 * 0.1);  // wheel radius 0.2 m
  EXPECT_NEAR(first_tilt_x, 2.0 - 0.25 - touch, 0.01);
  EXPECT_NEAR(last_tilt_x, 2.0 + 0.25, 0.01);
  EXPECT_GT(m.pose().x_m, 3.0);
  EXPECT_NEAR(m.pose().z_m, 0.1, 1e-9);
  EXPECT_NEAR(m.pose().pitch_rad, 0.0, 1e-9);
}

TEST(BaseModel, RollsLeftSideUpAlongAStepToItsLeft) {
  BaseSimConfig c;
  c.floor_z = [](double /*x*/, double y) { return y >= 0.0 ? 0.06 : 0.0; };
  c.start = {0.0, -0.1, 0.0};  // left wheels (y = +0.2) up, right wheels (y = -0.4) down
  c.odometry = no_errors();
  BaseModel m(c);
  EXPECT_NEAR(m.pose().roll_rad, std::asin(0.1 / std::sqrt(1.0 + 0.01)), 1e-6);
  EXPECT_NEAR(m.pose().pitch_rad, 0.0, 1e-9);
  EXPECT_NEAR(m.pose().z_m, 0.03, 1e-9);
  // The base frame agrees: its left (y) axis points up, forward stays level.
  const Eigen::Isometry3d t = base_transform(m.pose());
  EXPECT_GT(t.linear().col(1).z(), 0.09);
  EXPECT_NEAR(t.linear().col(0).z(), 0.0, 1e-9);
}

TEST(BaseModel, WheelScaleErrorsShowInTheCountsAgainstTheTruth) {
  BaseSimConfig c;  // defaults: left +0.5 %, right -0.3 %
  BaseModel m(c);
  Driver d{m};
  d.run(10.0, 0.5, 0.0);
  const BasePose& p = m.pose();
  const BaseModel::Odometry o = m.odometry();
  ASSERT_GT(p.left_m, 4.5);
  EXPECT_NEAR(o.left_m / p.left_m, 1.005, 1e-9);
  EXPECT_NEAR(o.right_m / p.right_m, 0.997, 1e-9);
  EXPECT_NEAR(p.left_m, p.right_m, 1e-9);  // the body itself drove straight
  EXPECT_EQ(o.step_events, 0u);
  // The record shows the same.
  const OdometryErrorRecord& last = m.error_records().back();
  EXPECT_NEAR(last.left_error_m, 0.005 * p.left_m, 5e-4);  // the last row is <= 0.1 s old
  EXPECT_LT(last.right_error_m, 0.0);
}

TEST(BaseModel, SkidSteerWheelsReportMoreTurnThanTheBodyMakesGrowingWithTurnRate) {
  for (const double w : {0.3, 1.0}) {
    BaseSimConfig c;
    c.odometry = no_errors();
    c.odometry.slip_per_rad_s = 0.1;
    BaseModel m(c);
    Driver d{m};
    d.run(1.0, 0.0, w);  // ramp up
    const double yaw0 = m.pose().yaw_rad;
    const BaseModel::Odometry o0 = m.odometry();
    d.run(2.0, 0.0, w);
    const BaseModel::Odometry o1 = m.odometry();
    const double wheel_turn = ((o1.right_m - o0.right_m) - (o1.left_m - o0.left_m)) / c.track_m;
    EXPECT_NEAR(wheel_turn / (m.pose().yaw_rad - yaw0), 1.0 + 0.1 * w, 1e-6) << "at " << w;
  }
}

TEST(BaseModel, GyroBiasShowsStandingStillAndScaleErrorWhileTurning) {
  BaseSimConfig c;
  c.gyro_bias_rad_s = 0.002;
  c.gyro_noise_rad_s = 0.001;
  c.odometry.gyro_scale = 0.01;
  BaseModel m(c);
  Driver d{m};
  double sum = 0.0;
  const int reads = 2000;
  for (int i = 0; i < reads; ++i) {
    d.run(0.005, 0.0, 0.0);
    sum += m.read_gyro(d.t);
  }
  EXPECT_NEAR(sum / reads, 0.002, 0.0001);  // noise 1 mrad/s over 2000 samples: sigma 22 µrad/s
  // Turn by a known angle: the integrated gyro reads (1 + scale) x the turn plus the bias.
  double integrated = 0.0;
  const double yaw0 = m.pose().yaw_rad;
  for (int i = 0; i < 1000; ++i) {
    d.run(0.005, 0.0, i < 800 ? 0.5 : 0.0);
    integrated += m.read_gyro(d.t) * 0.005;
  }
  const double turn = m.pose().yaw_rad - yaw0;
  ASSERT_GT(turn, 1.5);
  EXPECT_NEAR(integrated, 1.01 * turn + 0.002 * 5.0, 0.002);
  EXPECT_NEAR(m.error_records().back().gyro_error_rad, 0.01 * m.pose().yaw_rad + 0.002 * 15.0,
              1e-3);
}

TEST(BaseModel, GyroBiasWalksWhenItsDensityIsSet) {
  BaseSimConfig c;
  c.odometry.gyro_bias_walk_rad_s_sqrt_s = 1e-4;
  BaseModel m(c);
  Driver d{m};
  d.run(100.0, 0.0, 0.0);
  // sigma after 100 s: 1 mrad/s; it has left its start value.
  EXPECT_NE(m.odometry().gyro_bias_rad_s, c.gyro_bias_rad_s);
  EXPECT_LT(std::abs(m.odometry().gyro_bias_rad_s - c.gyro_bias_rad_s), 0.006);
}

// Drives ahead over `floor` from (0, 0, yaw) for 10 s; keeps the true x at every tick.
struct Crossing {
  BaseModel model;
  core::MonoTime t0;
  std::vector<double> x;  // at t0 + (i + 1) ms
  double x_at(core::MonoTime t) const {
    return x[static_cast<std::size_t>((t - t0) / std::chrono::milliseconds(1)) - 1];
  }
};

Crossing cross(FloorHeightFn floor, std::uint32_t seed, double yaw = 0.0) {
  BaseSimConfig c;
  c.floor_z = std::move(floor);
  c.seed = seed;
  c.start = {0.0, 0.0, yaw};
  c.odometry.gyro_bias_walk_rad_s_sqrt_s = 1e-5;
  Crossing run{BaseModel(c), core::mono_from_ns(5'000'000'000), {}};
  Driver d{run.model, run.t0};
  for (int i = 0; i < 10000; ++i) {
    d.run(kDt, 0.4, 0.0);
    run.x.push_back(run.model.pose().x_m);
  }
  return run;
}

// A 10 cm step down at x = 2.
double step_down_at_2(double x, double /*y*/) { return x < 2.0 ? 0.1 : 0.0; }

TEST(BaseModel, StepBurstsHappenOnlyWhereAWheelCrossesAStep) {
  const Crossing flat = cross(nullptr, 7);
  EXPECT_EQ(flat.model.odometry().step_events, 0u);
  for (const OdometryErrorRecord& r : flat.model.error_records()) {
    EXPECT_EQ(r.event, OdometryErrorRecord::Event::kSample);
    EXPECT_EQ(r.gyro_step_rad_s, 0.0);
  }

  for (const FloorHeightFn& floor : {FloorHeightFn(step_at_2), FloorHeightFn(step_down_at_2)}) {
    const Crossing stepped = cross(floor, 7);
    EXPECT_EQ(stepped.model.odometry().step_events, 4u);  // each of the four wheels once
    int on = 0, off = 0;
    for (const OdometryErrorRecord& r : stepped.model.error_records()) {
      if (r.event == OdometryErrorRecord::Event::kSample) continue;
      (r.event == OdometryErrorRecord::Event::kStepOn ? on : off) += 1;
      ASSERT_GE(r.wheel, 0);
      ASSERT_LE(r.wheel, 3);
      // The wheel's axle is within one wheel radius of the step line when it happens.
      const double axle = stepped.x_at(r.time) + (r.wheel < 2 ? 0.25 : -0.25);
      EXPECT_NEAR(axle, 2.0, 0.2 + 0.001) << "wheel " << r.wheel << " at " << r.t_s << " s";
      if (r.event == OdometryErrorRecord::Event::kStepOn) {
        EXPECT_GT(r.step_m, 0.005);
        EXPECT_GT(r.wheel % 2 == 0 ? r.left_spin : r.right_spin, 0.0);
        EXPECT_NE(r.gyro_step_rad_s, 0.0);
      }
    }
    EXPECT_EQ(on, 4);
    EXPECT_EQ(off, 4);
    // The step's errors are large: centimetres of extra counts where the flat run had
    // millimetres, and a disturbed gyro.
    const OdometryErrorRecord& f = flat.model.error_records().back();
    const OdometryErrorRecord& s = stepped.model.error_records().back();
    std::printf(
        "a 10 cm step: wheel errors left %+.1f mm, right %+.1f mm (flat %+.1f, %+.1f), "
        "gyro %+.2f deg (flat %+.2f)\n",
        s.left_error_m * 1e3, s.right_error_m * 1e3, f.left_error_m * 1e3, f.right_error_m * 1e3,
        s.gyro_error_rad * 180 / std::numbers::pi, f.gyro_error_rad * 180 / std::numbers::pi);
    EXPECT_GT(s.left_error_m - f.left_error_m, 0.02);
    EXPECT_GT(s.right_error_m - f.right_error_m, 0.02);
    EXPECT_GT(std::abs(s.gyro_error_rad - f.gyro_error_rad), 0.002);
  }
}

TEST(BaseModel, CrossingAStepAtAnAngleYawsTheBodyAsOneSideIsHeldBack) {
  const Crossing m = cross(step_at_2, 3, 0.5);
  EXPECT_EQ(m.model.odometry().step_events, 4u);
  EXPECT_GT(std::abs(m.model.pose().yaw_rad - 0.5), 0.002);
  const Crossing flat = cross(nullptr, 3, 0.5);
  EXPECT_NEAR(flat.model.pose().yaw_rad, 0.5, 1e-12);
}

TEST(BaseModel, TheSameSeedRepeatsEveryErrorAndAnotherSeedDoesNot) {
  const auto csv = [](std::uint32_t seed) {
    return odometry_errors_csv(cross(step_at_2, seed, 0.3).model.error_records());
  };
  const std::string a = csv(11), b = csv(11), other = csv(12);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, other);
  // The documented header, then one line per record.
  EXPECT_EQ(a.substr(0, a.find('\n')),
            "mono_ns,t_s,event,wheel,left_scale,right_scale,slip,gyro_scale,gyro_bias_rad_s,"
            "gyro_step_rad_s,left_spin,right_spin,left_drag,right_drag,left_error_m,right_error_m,"
            "gyro_error_rad,step_m");
  EXPECT_NE(a.find(",step_on,"), std::string::npos);
}

TEST(BaseModel, TheInclinometerReportsTheTruePitchAndRollWithNoise) {
  BaseSimConfig c;
  c.floor_z = [](double x, double /*y*/) { return x >= 0.0 ? 0.05 : 0.0; };  // front up
  c.incline_noise_rad = 0.0005;
  BaseModel m(c);
  const double truth = m.pose().pitch_rad;
  ASSERT_NEAR(truth, -std::atan(0.05 / 0.5), 1e-6);
  double sum = 0.0, sq = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const double p = m.read_incline().first - truth;
    sum += p;
    sq += p * p;
  }
  EXPECT_NEAR(sum / 1000, 0.0, 1e-4);
  EXPECT_NEAR(std::sqrt(sq / 1000), 0.0005, 1e-4);
}

TEST(BaseModel, SonarCastsFromTheRimThroughTheGivenRangeFunction) {
  BaseSimConfig c;
  std::vector<Eigen::Vector3d> origins, dirs;
  c.sonar_range = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_m,
                      core::MonoTime) -> std::optional<double> {
    origins.push_back(o);
    dirs.push_back(d);
    EXPECT_EQ(max_m, 10.0);
    // A wall at x = 3.
    if (d.x() <= 1e-9) return std::nullopt;
    return (3.0 - o.x()) / d.x();
  };
  BaseModel m(c);
  const std::optional<double> ahead = m.read_sonar(0, core::MonoTime{});
  ASSERT_TRUE(ahead);
  EXPECT_NEAR(*ahead, 3.0 - 0.35, 1e-9);  // the straight ray is the shortest
  ASSERT_EQ(origins.size(), 5u);
  EXPECT_NEAR(origins[0].x(), 0.35, 1e-12);
  EXPECT_NEAR(origins[0].z(), 0.3, 1e-12);
  for (const Eigen::Vector3d& d : dirs) EXPECT_NEAR(d.norm(), 1.0, 1e-12);
  EXPECT_FALSE(m.read_sonar(4, core::MonoTime{}));  // looking backwards: no wall
  // Without a function: the rectangular room (10 x 8 m).
  BaseModel room(BaseSimConfig{});
  EXPECT_NEAR(*room.read_sonar(0, core::MonoTime{}), 5.0 - 0.35, 1e-9);
  EXPECT_NEAR(*room.read_sonar(2, core::MonoTime{}), 4.0 - 0.35, 1e-9);
}

}  // namespace
}  // namespace yawscan::sim
