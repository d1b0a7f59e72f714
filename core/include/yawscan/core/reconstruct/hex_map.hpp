// The layered hexahedral map of paper 000 §4.1: one scan's points, taken from one scanning
// position, sorted into height layers of `layer_m` (the paper's Δy; our z is its y) and each layer
// tessellated into square cells of `cell_m` (Δc) around the scanner. Per (layer, cell) voxel:
//  * the detection probability P = T(r, n) = 1 − exp(−n / n_full(r)), n the points in the voxel
//    and n_full(r) the points a surface filling the voxel's face returns at range r with the
//    scanner's angular steps: (Δc / (r·Δθ))·(Δy / (r·Δφ)), at least 1 (docs/reconstruction.md);
//  * its state: occupied where P >= occupied_probability or it holds occupied_points points (a
//    surface seen edge-on returns fewer than n_full); empty where a beam passed through it
//    to a point beyond (3D traversal from the scanner); unknown otherwise.
// Per cell, over its layers: conflicted when the layers' states differ (partially occluded
// space: a table over unknown floor); the motion parameter m (§4.1), over the layers the robot's
// body passes through (below robot_height_m): flood fill from the scanner's cell through cells
// without an occupied body layer (the occupied cells' surfaces grown by the robot's radius) —
// movable (1) where every body layer is empty, possibly movable (0.5) where they are all unknown or
// the cell is conflicted without an occupied one (reached but not entered further), immovable (0)
// where not reached; HAC and CAC by virtual lines radiated from the cell until they meet a cell
// occupied in the scanner's layer, counting the unknown voxels and the conflicted cells they pass;
// the scanning coverage S = m·(hac + β·cac) (eq. 2). Pure; one verb.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "yawscan/core/registration/points_view.hpp"

namespace yawscan::core::reconstruct {

struct HexMapConfig {
  double cell_m = 0.1;        // Δc
  double layer_m = 0.4;       // Δy
  double floor_z_m = 0.0;     // the floor's height in the points' frame
  double min_height_m = 0.1;  // layers span this ...
  double max_height_m = 2.5;  // ... to this above the floor (the floor itself is not a layer)
  double radius_m = 20.0;     // r_max: the map covers +- this around the scanner
  double line_step_rad = 0.0174533;   // Δθ, the drive's step between lines (1 deg)
  double beam_step_rad = 0.0174533;   // Δφ, the fan's step between beams (1 deg)
  double occupied_probability = 0.3;  // P(n = 0.36 n_full): a surface seen obliquely still counts
  int occupied_points = 4;      // ... and so does a voxel with this many points (edge-on); 0: off
  double robot_radius_m = 0.3;  // occupied cells block the robot this far around them
  double robot_height_m = 1.0;  // only layers below this block it (a door's lintel not)
  int virtual_lines = 64;       // per cell for HAC and CAC
  double line_range_m = 0.0;    // a virtual line ends this far from its cell (0: at the map's edge)
  double beta = 1.0;            // CAC's weight: small = fast, large = detailed reconstruction
  int candidate_stride = 1;     // HAC/CAC/S for every n-th cell in x and y (others 0)
};

enum class VoxelState : std::uint8_t { kUnknown = 0, kEmpty = 1, kOccupied = 2 };
enum class Motion : std::uint8_t { kImmovable = 0, kPossiblyMovable = 1, kMovable = 2 };

struct HexMap {
  int size = 0;  // cells per side (square, the scanner's cell in the middle)
  int layers = 0;
  Eigen::Vector2d origin{0, 0};  // world x, y of cell (0, 0)'s lower corner
  double cell_m = 0.1;
  // Index of the scanner's cell (the middle one for a single scan); -1 when the scanner is
  // outside the map, and then no cell is movable.
  int scanner_cell = 0;
  // Per voxel, index layer * size * size + cell (cell = iy * size + ix).
  std::vector<float> probability;
  std::vector<VoxelState> state;
  // Per cell.
  std::vector<std::uint8_t> conflicted;
  std::vector<std::uint8_t> blocked;  // an occupied layer within robot_radius_m
  std::vector<Motion> motion;
  std::vector<float> hac, cac, coverage;

  int cell_of(double x, double y) const;  // -1 outside
  Eigen::Vector2d centre(int cell) const;
  double motion_value(int cell) const;  // m: 1, 0.5, 0
  VoxelState at(int layer, int cell) const {
    return state[std::size_t(layer) * std::size_t(size) * std::size_t(size) + std::size_t(cell)];
  }
};

// Many scans in one map (the registered model): each point adds 1 / n_full(r) to its voxel's
// evidence, r from its own scan's scanner, P = 1 − exp(−evidence) (one scan: the formula above);
// a voxel any beam crossed is crossed. map() then classifies, and computes motion, HAC, CAC and S
// as seen from where the robot's scanner is now. The grid is fixed at construction: ±radius_m
// about `centre`.
class HexMapAccumulator {
 public:
  HexMapAccumulator(const Eigen::Vector2d& centre, const HexMapConfig& config);
  // A map whose cell (0, 0) has its lower corner at `min` (radius_m chosen to cover `max`), so
  // that its cells are those of a grid with the same origin and cell size.
  static HexMapAccumulator covering(const Eigen::Vector2d& min, const Eigen::Vector2d& max,
                                    HexMapConfig config);
  void add(const registration::PointsView& points, const Eigen::Vector3d& scanner);
  HexMap map(const Eigen::Vector3d& scanner) const;
  std::size_t scans() const { return scans_; }
  const HexMapConfig& config() const { return config_; }

 private:
  HexMapConfig config_;
  int half_ = 0, size_ = 0, layers_ = 0;
  Eigen::Vector2d origin_{0, 0};
  double z0_ = 0.0;
  std::vector<float> evidence_;
  std::vector<std::uint16_t> count_;
  std::vector<float> offset_x_, offset_y_;  // sums of the points' offsets in their cells (cells)
  std::vector<std::uint8_t> crossed_;
  std::size_t scans_ = 0;
};

// One scan: `points` in the world frame, `scanner` the scanner's centre there; the map centred on
// it.
HexMap build_hex_map(const registration::PointsView& points, const Eigen::Vector3d& scanner,
                     const HexMapConfig& config);

}  // namespace yawscan::core::reconstruct
