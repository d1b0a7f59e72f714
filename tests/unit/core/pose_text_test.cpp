// Poses as text (core/formats/pose_text.hpp): the three forms, round trips, and refusals.
#include "yawscan/core/formats/pose_text.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>

namespace yawscan::core::formats {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(PoseText, ReadsPlanarSixNumberAndMatrixForms) {
  const auto planar = parse_pose_text("1.5,-2,90");
  ASSERT_TRUE(planar) << planar.error().message;
  EXPECT_TRUE(planar->translation().isApprox(Eigen::Vector3d(1.5, -2, 0)));
  EXPECT_TRUE((planar->linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));

  const auto six = parse_pose_text("1 2 3, 10 20 30");
  ASSERT_TRUE(six) << six.error().message;
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(20 * kDeg, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  EXPECT_TRUE(six->linear().isApprox(r, 1e-12));

  const auto m = parse_pose_text("0 -1 0 4\n1 0 0 5\n0 0 1 6\n0 0 0 1\n");
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_TRUE(m->translation().isApprox(Eigen::Vector3d(4, 5, 6)));
  EXPECT_TRUE((m->linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
}

TEST(PoseText, FormatsPosesThatReadBack) {
  const auto p = parse_pose_text("0.25,-3.5,0.1,2,-4,170");
  ASSERT_TRUE(p);
  const auto again = parse_pose_text(format_pose_text(*p));
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_TRUE(again->isApprox(*p, 1e-12));
}

TEST(PoseText, FormatsSmallAnglesAsSmallAngles) {
  const auto p = parse_pose_text("1,2,3,-0.3,0.5,-0.2");
  ASSERT_TRUE(p);
  const std::string text = format_pose_text(*p);
  double v[6];
  ASSERT_EQ(std::sscanf(text.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4],
                        &v[5]),
            6);
  EXPECT_NEAR(v[3], -0.3, 1e-9);
  EXPECT_NEAR(v[4], 0.5, 1e-9);
  EXPECT_NEAR(v[5], -0.2, 1e-9);
}

TEST(PoseText, RefusesWhatIsNoPose) {
  for (const char* bad : {"", "1,2", "1,2,3,4", "1,2,x", "1,2,nan", "1,2,3,4,5,6,7",
                          "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 9",                    // 17 numbers
                          "2 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1",                      // not a rotation
                          "1 0 0 0 0 1 0 0 0 0 -1 0 0 0 0 1",                     // a reflection
                          "1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1",                      // last row
                          "1e200 -1e200 0 0 1e200 1e200 0 0 0 0 1 0 0 0 0 1"}) {  // NaN
    const auto r = parse_pose_text(bad);
    EXPECT_FALSE(r) << "'" << bad << "'";
    if (!r) {
      EXPECT_NE(r.error().message.find("pose"), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace yawscan::core::formats
