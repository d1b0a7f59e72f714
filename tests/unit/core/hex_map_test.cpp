// The layered hexahedral map (paper 000 §4.1) of a scan of the synthetic room (10 x 8 x 3 m, a
// table-high box in front of the east wall): walls occupied, the room empty, outside unknown; the
// space behind the box conflicted (seen above it, hidden below); the motion parameter movable in
// the room, possibly movable at the hidden space, immovable at the walls and beyond; and the
// scanning coverage S highest where a scan would reveal the hidden space, zero where nothing is
// left to see or the robot cannot go.
#include "yawscan/core/reconstruct/hex_map.hpp"

#include <gtest/gtest.h>

#include "synthetic_room.hpp"

namespace yawscan::core::reconstruct {
namespace {

HexMapConfig room_config() {
  HexMapConfig c;
  c.radius_m = 12.0;
  c.candidate_stride = 2;
  return c;
}

class RoomMap : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Cloud scan = test::scan_room(ScanPattern::kYawing, 3.0, 4.0, 0.0);
    map_ =
        new HexMap(build_hex_map(registration::world_points(scan), {3.0, 4.0, 0.8}, room_config()));
  }
  static void TearDownTestSuite() {
    delete map_;
    map_ = nullptr;
  }
  static int cell(double x, double y) {
    const int c = map_->cell_of(x, y);
    EXPECT_GE(c, 0) << x << ", " << y;
    return c;
  }
  static HexMap* map_;
};
HexMap* RoomMap::map_ = nullptr;

TEST_F(RoomMap, HasTheLayersAndCellsConfigured) {
  const HexMap& m = *map_;
  EXPECT_EQ(m.size, 241);  // +-12 m at 10 cm, the scanner's cell in the middle
  EXPECT_EQ(m.layers, 6);  // 0.1 .. 2.5 m in 0.4 m layers
  EXPECT_EQ(m.cell_of(3.0, 4.0), m.scanner_cell);
  EXPECT_NEAR((m.centre(m.scanner_cell) - Eigen::Vector2d(3.0, 4.0)).norm(), 0.0, 1e-9);
  EXPECT_EQ(m.cell_of(-20.0, 4.0), -1);
}

TEST_F(RoomMap, WallsAreOccupiedTheRoomEmptyAndOutsideUnknown) {
  const HexMap& m = *map_;
  for (int layer = 0; layer < m.layers; ++layer) {
    EXPECT_EQ(m.at(layer, cell(5.0, 4.0)), VoxelState::kEmpty) << layer;
    EXPECT_EQ(m.at(layer, cell(-1.0, 4.0)), VoxelState::kUnknown) << layer;
  }
  // The west wall (x = 0) in the cell just inside or at it, in every layer.
  for (int layer = 0; layer < m.layers; ++layer) {
    const VoxelState a = m.at(layer, cell(0.02, 4.0)), b = m.at(layer, cell(-0.02, 4.0));
    EXPECT_TRUE(a == VoxelState::kOccupied || b == VoxelState::kOccupied) << layer;
  }
  EXPECT_GT(m.probability[std::size_t(m.cell_of(-0.02, 4.0))] +
                m.probability[std::size_t(m.cell_of(0.02, 4.0))],
            0.5f);
}

TEST_F(RoomMap, TheSpaceBehindTheBoxIsConflicted) {
  const HexMap& m = *map_;
  // Behind the box (x 7..10, y 2..5) seen from (3, 4): hidden below its top (1.2 m), seen above.
  const int behind = cell(8.5, 3.5);
  EXPECT_TRUE(m.conflicted[std::size_t(behind)]);
  EXPECT_EQ(m.at(0, behind), VoxelState::kUnknown);
  EXPECT_EQ(m.at(m.layers - 1, behind), VoxelState::kEmpty);
  EXPECT_FALSE(m.conflicted[std::size_t(cell(5.0, 6.5))]);  // open floor in view
  // The box itself: occupied below its top, empty above.
  const int box = cell(6.0, 3.5);  // the cell holding its front face (x = 6)
  EXPECT_EQ(m.at(1, box), VoxelState::kOccupied);
  EXPECT_EQ(m.at(m.layers - 1, box), VoxelState::kEmpty);
}

TEST_F(RoomMap, MotionIsMovableInTheRoomAndImmovableAtWallsAndBeyond) {
  const HexMap& m = *map_;
  EXPECT_EQ(m.motion[std::size_t(m.scanner_cell)], Motion::kMovable);
  EXPECT_EQ(m.motion[std::size_t(cell(5.0, 6.5))], Motion::kMovable);
  EXPECT_EQ(m.motion[std::size_t(cell(1.0, 1.0))], Motion::kMovable);
  EXPECT_EQ(m.motion[std::size_t(cell(0.1, 4.0))], Motion::kImmovable);   // within the radius
  EXPECT_EQ(m.motion[std::size_t(cell(-2.0, 4.0))], Motion::kImmovable);  // outside
  EXPECT_EQ(m.motion[std::size_t(cell(6.5, 3.5))], Motion::kImmovable);   // the box
  // Behind the box the robot has not seen the floor: reached, possibly movable at best.
  EXPECT_NE(m.motion[std::size_t(cell(8.5, 3.5))], Motion::kMovable);
  EXPECT_DOUBLE_EQ(m.motion_value(m.scanner_cell), 1.0);
}

TEST_F(RoomMap, CoverageIsHighestWhereTheHiddenSpaceIsInView) {
  const HexMap& m = *map_;
  // Beside the box, looking behind it, versus the scanner's own place (everything seen) and the
  // room's far corner (the box hides the hidden space from there too).
  float best = 0.0f;
  int best_cell = -1;
  for (std::size_t c = 0; c < m.coverage.size(); ++c)
    if (m.coverage[c] > best) {
      best = m.coverage[c];
      best_cell = int(c);
    }
  ASSERT_GE(best_cell, 0);
  const Eigen::Vector2d at = m.centre(best_cell);
  EXPECT_GT(at.x(), 6.0) << at.transpose();  // past the box's front, by its side
  EXPECT_GT(best, 2.0f * m.coverage[std::size_t(m.scanner_cell)]);
  for (std::size_t c = 0; c < m.coverage.size(); ++c) {
    if (m.motion[c] == Motion::kImmovable) {
      EXPECT_EQ(m.coverage[c], 0.0f) << c;
    }
  }
  // CAC counts the conflicted cells a line passes: beta weighs them in.
  HexMapConfig detailed = room_config();
  detailed.beta = 10.0;
  const Cloud scan = test::scan_room(ScanPattern::kYawing, 3.0, 4.0, 0.0);
  const HexMap d = build_hex_map(registration::world_points(scan), {3.0, 4.0, 0.8}, detailed);
  EXPECT_GT(d.coverage[std::size_t(best_cell)], m.coverage[std::size_t(best_cell)]);
  EXPECT_EQ(d.hac[std::size_t(best_cell)], m.hac[std::size_t(best_cell)]);
}

// Virtual lines limited to a range count only the unknown space within it; a range beyond the
// map's edge is the unlimited line.
TEST_F(RoomMap, ALineRangeCountsTheHiddenSpaceWithinIt) {
  const HexMap& m = *map_;
  const Cloud scan = test::scan_room(ScanPattern::kYawing, 3.0, 4.0, 0.0);
  const auto with_range = [&](double range_m) {
    HexMapConfig c = room_config();
    c.line_range_m = range_m;
    return build_hex_map(registration::world_points(scan), {3.0, 4.0, 0.8}, c);
  };
  const HexMap near = with_range(0.5), far = with_range(100.0);
  double all = 0.0, within = 0.0;
  for (std::size_t c = 0; c < m.hac.size(); ++c) {
    EXPECT_EQ(far.hac[c], m.hac[c]) << c;
    EXPECT_LE(near.hac[c], m.hac[c]) << c;
    all += double(m.hac[c]);
    within += double(near.hac[c]);
  }
  EXPECT_GT(all, 0.0);
  EXPECT_LT(within, 0.5 * all);
}

// The accumulated map of two scans: the second, from beside the box's far end, sees the floor
// the first could not, so the space behind the box becomes empty and movable; a scanner outside
// the map leaves nothing movable and nothing to score.
TEST(HexMapAccumulator, ASecondScanRevealsTheSpaceBehindTheBox) {
  HexMapAccumulator acc({5.0, 4.0}, room_config());
  const Cloud a = test::scan_room(ScanPattern::kYawing, 3.0, 4.0, 0.0);
  acc.add(registration::world_points(a), {3.0, 4.0, 0.8});
  const HexMap one = acc.map({3.0, 4.0, 0.8});
  const int behind = one.cell_of(8.5, 3.5);
  ASSERT_GE(behind, 0);
  EXPECT_EQ(one.at(0, behind), VoxelState::kUnknown);
  EXPECT_NE(one.motion[std::size_t(behind)], Motion::kMovable);

  const Cloud b = test::scan_room(ScanPattern::kYawing, 8.5, 6.5, 0.0);
  acc.add(registration::world_points(b), {8.5, 6.5, 0.8});
  EXPECT_EQ(acc.scans(), 2u);
  const HexMap two = acc.map({3.0, 4.0, 0.8});
  EXPECT_EQ(two.at(0, behind), VoxelState::kEmpty);
  EXPECT_EQ(two.motion[std::size_t(behind)], Motion::kMovable);
  EXPECT_EQ(two.scanner_cell, two.cell_of(3.0, 4.0));
  // The walls stay occupied, the box too.
  EXPECT_EQ(two.at(1, two.cell_of(6.0, 3.5)), VoxelState::kOccupied);
  EXPECT_TRUE(two.blocked[std::size_t(two.cell_of(0.05, 4.0))] ||
              two.blocked[std::size_t(two.cell_of(-0.05, 4.0))]);

  const HexMap out = acc.map({30.0, 4.0, 0.8});
  EXPECT_EQ(out.scanner_cell, -1);
  for (std::size_t c = 0; c < out.motion.size(); ++c) {
    ASSERT_EQ(out.motion[c], Motion::kImmovable) << c;
    ASSERT_EQ(out.coverage[c], 0.0f) << c;
  }
}

// A 0.9 m door whose frame lies exactly on cell edges (x = 0 and 0.9 in a map centred at
// x = 0.45), its faces' points dithering 4 mm either side: the robot (radius 0.3 m) may stand
// wherever its centre is 0.3 m from the frame, so the three cells whose centres are 0.35..0.55
// stay free and it passes into the room beyond; the cells 0.25 m from the frame are blocked.
// Growing from the occupied cells' centres instead would leave one cell of the door free.
TEST(HexMap, ADoorOnCellEdgesKeepsItsWidthForTheRobot) {
  std::vector<float> x, y, z;
  auto add = [&](double px, double py, double pz) {
    x.push_back(float(px));
    y.push_back(float(py));
    z.push_back(float(pz));
  };
  const Eigen::Vector3d scanner(0.45, 3.0, 0.8);
  int k = 0;
  for (double pz = 0.12; pz < 2.0; pz += 0.05) {
    for (double px = -3.0; px < 4.0; px += 0.02)  // the wall's face at y = 4, the door's gap out
      if (px <= 0.0 || px >= 0.9) add(px, 4.0 + ((k++ % 2) ? 0.004 : -0.004), pz);
    for (double py = 4.0; py < 4.2; py += 0.01) {  // the frame's faces
      const double d = (k++ % 2) ? 0.004 : -0.004;
      add(0.0 + d, py, pz);
      add(0.9 + d, py, pz);
    }
    for (double px = 0.05; px < 0.85; px += 0.02)  // the far wall through the door
      add(scanner.x() + (px - scanner.x()) * 5.0, 8.0, pz);
  }
  // The floor (below the first layer): its beams cross the low layers.
  for (double py = 0.5; py < 7.9; py += 0.05)
    for (double px = -2.9; px < 3.9; px += 0.05) {
      const double at_door = scanner.x() + (px - scanner.x()) * (1.0 / (py - scanner.y()));
      if (py < 3.95 || (at_door > 0.05 && at_door < 0.85)) add(px, py, 0.0);
    }
  const registration::PointsView points{x.data(), y.data(), z.data(), nullptr,
                                        nullptr,  nullptr,  x.size()};
  const HexMap m = build_hex_map(points, scanner, room_config());
  ASSERT_NEAR(m.origin.x() + 116 * m.cell_m, 0.0, 1e-9);  // the frame on a cell edge
  for (const double py : {4.05, 4.15}) {
    for (const double px : {0.35, 0.45, 0.55})
      EXPECT_FALSE(m.blocked[std::size_t(m.cell_of(px, py))]) << px << ", " << py;
    for (const double px : {0.25, 0.65})
      EXPECT_TRUE(m.blocked[std::size_t(m.cell_of(px, py))]) << px << ", " << py;
  }
  EXPECT_EQ(m.motion[std::size_t(m.cell_of(0.45, 5.0))], Motion::kMovable);
  EXPECT_EQ(m.motion[std::size_t(m.cell_of(0.45, 3.5))], Motion::kMovable);
}

}  // namespace
}  // namespace yawscan::core::reconstruct
