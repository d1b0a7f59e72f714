// Dynamic-object masking (paper 000 §6.1): narrow bands of lines breaking away from the surface
// on both sides are masked (a person passing, salt-and-pepper noise); wide objects, edges, runs
// beside no-returns and the scan's seam (with wrap) behave as documented.
#include "yawscan/core/dynamic_mask.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace yawscan::core {
namespace {

constexpr int kLines = 360, kBeams = 50;

// A cylinder of radius 5 m around the scanner: every line sees the same; `ranges` edits it.
struct Scan {
  std::vector<float> range = std::vector<float>(kLines * kBeams, 5.0f);
  std::vector<float> intensity = std::vector<float>(kLines * kBeams, 0.5f);
  float& r(int l, int b) { return range[std::size_t(l * kBeams + b)]; }
  Cloud cloud() const {
    Cloud c;
    for (int l = 0; l < kLines; ++l)
      for (int b = 0; b < kBeams; ++b) {
        const float v = range[std::size_t(l * kBeams + b)];
        if (v <= 0.0f) continue;  // no return
        CloudPoint p;
        p.range_m = v;
        p.intensity = intensity[std::size_t(l * kBeams + b)];
        p.line = std::uint32_t(l);
        p.beam = std::uint16_t(b);
        c.push(p);
      }
    return c;
  }
};

std::size_t index_of(const Cloud& c, int l, int b) {
  for (std::size_t i = 0; i < c.size(); ++i)
    if (int(c.line[i]) == l && int(c.beam[i]) == b) return i;
  ADD_FAILURE() << "no point " << l << "/" << b;
  return 0;
}

TEST(DynamicMask, MasksAPassingPersonAndSaltAndPepperButNotTheScene) {
  Scan s;
  for (int l = 100; l < 103; ++l)
    for (int b = 10; b < 35; ++b) s.r(l, b) = 2.0f;  // a person, 3 lines wide
  s.r(200, 40) = 7.5f;                               // a spike behind the wall
  s.r(201, 5) = 4.0f;                                // and one in front
  const Cloud c = s.cloud();
  std::vector<std::int32_t> grid;
  std::vector<std::uint8_t> masked;
  const auto stats = mask_dynamic(c, {}, grid, masked);
  EXPECT_EQ(stats.masked, 3u * 25u + 2u);
  EXPECT_EQ(stats.runs, 25u + 2u);
  EXPECT_TRUE(masked[index_of(c, 101, 20)]);
  EXPECT_TRUE(masked[index_of(c, 200, 40)]);
  EXPECT_TRUE(masked[index_of(c, 201, 5)]);
  EXPECT_FALSE(masked[index_of(c, 99, 20)]);
  EXPECT_FALSE(masked[index_of(c, 103, 20)]);
  const Cloud kept = without_masked(c, masked);
  EXPECT_EQ(kept.size(), c.size() - stats.masked);
}

TEST(DynamicMask, KeepsWideObjectsEdgesAndRunsBesideNoReturns) {
  Scan s;
  for (int l = 50; l < 56; ++l) s.r(l, 20) = 3.0f;    // 6 lines: wider than the mask
  for (int l = 150; l < 250; ++l) s.r(l, 30) = 4.0f;  // a step: the surface changes
  s.r(300, 10) = 2.0f;                                // a spike ...
  s.r(301, 10) = 0.0f;                                // ... beside a no-return
  const Cloud c = s.cloud();
  std::vector<std::int32_t> grid;
  std::vector<std::uint8_t> masked;
  EXPECT_EQ(mask_dynamic(c, {}, grid, masked).masked, 0u);
  DynamicMaskConfig wide;
  wide.max_width_lines = 6;
  EXPECT_EQ(mask_dynamic(c, wide, grid, masked).masked, 6u);
  EXPECT_EQ(mask_dynamic(c, {.max_width_lines = 0}, grid, masked).masked, 0u);
}

TEST(DynamicMask, WrapsRoundTheSeamOfAFullTurn) {
  Scan s;
  s.r(359, 7) = 2.0f;
  s.r(0, 7) = 2.0f;
  const Cloud c = s.cloud();
  std::vector<std::int32_t> grid;
  std::vector<std::uint8_t> masked;
  EXPECT_EQ(mask_dynamic(c, {}, grid, masked).masked, 2u);
  DynamicMaskConfig open;
  open.wrap = false;
  EXPECT_EQ(mask_dynamic(c, open, grid, masked).masked, 0u);  // no line before line 0
}

TEST(DynamicMask, CanRequireADifferentIntensityToo) {
  Scan s;
  s.r(10, 3) = 2.0f;  // same intensity as the wall
  s.r(20, 3) = 2.0f;
  s.intensity[std::size_t(20 * kBeams + 3)] = 0.9f;
  const Cloud c = s.cloud();
  std::vector<std::int32_t> grid;
  std::vector<std::uint8_t> masked;
  EXPECT_EQ(mask_dynamic(c, {}, grid, masked).masked, 2u);
  DynamicMaskConfig both;
  both.intensity_step = 0.2;
  EXPECT_EQ(mask_dynamic(c, both, grid, masked).masked, 1u);
  EXPECT_TRUE(masked[index_of(c, 20, 3)]);
}

TEST(DynamicMask, ToleranceGrowsWithRange) {
  Scan s;
  for (float& r : s.range) r = 20.0f;
  s.r(5, 5) = 20.3f;  // within 2 % of 20 m: the same surface
  s.r(9, 5) = 21.0f;  // beyond
  const Cloud c = s.cloud();
  std::vector<std::int32_t> grid;
  std::vector<std::uint8_t> masked;
  EXPECT_EQ(mask_dynamic(c, {}, grid, masked).masked, 1u);
  EXPECT_TRUE(masked[index_of(c, 9, 5)]);
}

}  // namespace
}  // namespace yawscan::core
