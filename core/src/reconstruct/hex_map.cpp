#include "yawscan/core/reconstruct/hex_map.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>

namespace yawscan::core::reconstruct {

int HexMap::cell_of(double x, double y) const {
  const double fx = std::floor((x - origin.x()) / cell_m),
               fy = std::floor((y - origin.y()) / cell_m);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < double(size) && fy < double(size))) return -1;
  return int(fy) * size + int(fx);
}

Eigen::Vector2d HexMap::centre(int cell) const {
  return origin + cell_m * Eigen::Vector2d(cell % size + 0.5, cell / size + 0.5);
}

double HexMap::motion_value(int cell) const {
  switch (motion[std::size_t(cell)]) {
    case Motion::kMovable:
      return 1.0;
    case Motion::kPossiblyMovable:
      return 0.5;
    default:
      return 0.0;
  }
}

namespace {

// Voxels a segment passes through, from a to b (exclusive of b's voxel), in grid units (x, y in
// cells, z in layers): Amanatides & Woo's traversal.
template <class Visit>
void traverse(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Visit visit) {
  Eigen::Vector3i v = a.array().floor().cast<int>();
  const Eigen::Vector3i end = b.array().floor().cast<int>();
  const Eigen::Vector3d d = b - a;
  Eigen::Vector3i step;
  Eigen::Vector3d t_max, t_delta;
  for (int k = 0; k < 3; ++k) {
    step[k] = d[k] > 0 ? 1 : (d[k] < 0 ? -1 : 0);
    if (step[k] == 0) {
      t_max[k] = t_delta[k] = std::numeric_limits<double>::infinity();
    } else {
      const double boundary = step[k] > 0 ? std::floor(a[k]) + 1.0 : std::floor(a[k]);
      t_max[k] = (boundary - a[k]) / d[k];
      t_delta[k] = 1.0 / std::abs(d[k]);
    }
  }
  for (int guard = 0; guard < 100000 && v != end; ++guard) {
    if (!visit(v)) return;
    int k = 0;
    if (t_max[1] < t_max[k]) k = 1;
    if (t_max[2] < t_max[k]) k = 2;
    if (t_max[k] > 1.0) return;
    v[k] += step[k];
    t_max[k] += t_delta[k];
  }
}

}  // namespace

HexMapAccumulator::HexMapAccumulator(const Eigen::Vector2d& centre, const HexMapConfig& config)
    : config_(config) {
  half_ = int(std::ceil(config.radius_m / config.cell_m - 1e-9));
  size_ = 2 * half_ + 1;
  layers_ = std::max(
      1, int(std::ceil((config.max_height_m - config.min_height_m) / config.layer_m - 1e-9)));
  origin_ = centre - Eigen::Vector2d::Constant((half_ + 0.5) * config.cell_m);
  z0_ = config.floor_z_m + config.min_height_m;
  const std::size_t voxels = std::size_t(size_) * std::size_t(size_) * std::size_t(layers_);
  evidence_.assign(voxels, 0.0f);
  count_.assign(voxels, 0);
  offset_x_.assign(voxels, 0.0f);
  offset_y_.assign(voxels, 0.0f);
  crossed_.assign(voxels, 0);
}

HexMapAccumulator HexMapAccumulator::covering(const Eigen::Vector2d& min,
                                              const Eigen::Vector2d& max, HexMapConfig config) {
  const double half = std::ceil(0.5 * (max - min).maxCoeff() / config.cell_m);
  config.radius_m = half * config.cell_m;
  HexMapAccumulator acc(min + Eigen::Vector2d::Constant((half + 0.5) * config.cell_m), config);
  acc.origin_ = min;  // exactly, whatever the rounding above
  return acc;
}

void HexMapAccumulator::add(const registration::PointsView& points,
                            const Eigen::Vector3d& scanner) {
  // Grid coordinates: x, y in cells, z in layers.
  auto grid = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d((p.x() - origin_.x()) / config_.cell_m,
                           (p.y() - origin_.y()) / config_.cell_m, (p.z() - z0_) / config_.layer_m);
  };
  auto inside = [&](const Eigen::Vector3i& v) {
    return v.x() >= 0 && v.y() >= 0 && v.z() >= 0 && v.x() < size_ && v.y() < size_ &&
           v.z() < layers_;
  };
  auto voxel = [&](const Eigen::Vector3i& v) {
    return (std::size_t(v.z()) * std::size_t(size_) + std::size_t(v.y())) * std::size_t(size_) +
           std::size_t(v.x());
  };
  const double face = config_.cell_m * config_.layer_m;
  const double per_sr = 1.0 / (config_.line_step_rad * config_.beam_step_rad);
  // Each point adds 1 / n_full(r) to its voxel, r from this scan's scanner to the voxel's centre;
  // the beams mark the voxels they crossed on their way.
  const Eigen::Vector3d s = grid(scanner);
  for (std::size_t i = 0; i < points.size; ++i) {
    const Eigen::Vector3d p = points.at(i).cast<double>();
    if (!p.allFinite()) continue;
    const Eigen::Vector3d g = grid(p);
    const Eigen::Vector3i v = g.array().floor().cast<int>();
    if (inside(v)) {
      const Eigen::Vector3d c(origin_.x() + (v.x() + 0.5) * config_.cell_m,
                              origin_.y() + (v.y() + 0.5) * config_.cell_m,
                              z0_ + (v.z() + 0.5) * config_.layer_m);
      const double r2 = std::max((c - scanner).squaredNorm(), config_.cell_m * config_.cell_m);
      evidence_[voxel(v)] += float(1.0 / std::max(1.0, face / r2 * per_sr));
      std::uint16_t& n = count_[voxel(v)];
      if (n < 65535) {
        ++n;
        offset_x_[voxel(v)] += float(g.x() - v.x());
        offset_y_[voxel(v)] += float(g.y() - v.y());
      }
    }
    traverse(s, g, [&](const Eigen::Vector3i& w) {
      if (inside(w)) crossed_[voxel(w)] = 1;
      return true;
    });
  }
  ++scans_;
}

HexMap build_hex_map(const registration::PointsView& points, const Eigen::Vector3d& scanner,
                     const HexMapConfig& config) {
  HexMapAccumulator acc(scanner.head<2>(), config);
  acc.add(points, scanner);
  return acc.map(scanner);
}

HexMap HexMapAccumulator::map(const Eigen::Vector3d& scanner) const {
  const HexMapConfig& config = config_;
  HexMap m;
  m.cell_m = config.cell_m;
  m.size = size_;
  m.layers = layers_;
  m.origin = origin_;
  const double z0 = z0_;
  const std::size_t cells = std::size_t(m.size) * std::size_t(m.size);
  const std::size_t voxels = cells * std::size_t(m.layers);
  m.scanner_cell = m.cell_of(scanner.x(), scanner.y());  // -1 outside: nothing is movable
  m.probability.assign(voxels, 0.0f);
  m.state.assign(voxels, VoxelState::kUnknown);
  for (std::size_t k = 0; k < voxels; ++k) {
    if (evidence_[k] <= 0.0f) {
      if (crossed_[k]) m.state[k] = VoxelState::kEmpty;
      continue;
    }
    const float p = float(1.0 - std::exp(-double(evidence_[k])));
    m.probability[k] = p;
    // A surface seen edge-on returns fewer points than n_full; a few points still make it one.
    const bool occupied = p >= float(config.occupied_probability) ||
                          (config.occupied_points > 0 && count_[k] >= config.occupied_points);
    m.state[k] = occupied ? VoxelState::kOccupied
                          : (crossed_[k] ? VoxelState::kEmpty : VoxelState::kUnknown);
  }

  // Per cell: conflicted over all layers; over the layers the robot's body passes through
  // (bottom below robot_height_m): occupied (then grown by the robot's radius into `blocked`),
  // all empty, all unknown; and occupied in the layer of the scanner's beams (`sight`), which
  // ends a virtual line (a door's lintel does not, a wall does).
  m.conflicted.assign(cells, 0);
  const int body = std::clamp(
      int(std::ceil((config.robot_height_m - config.min_height_m) / config.layer_m - 1e-9)), 1,
      m.layers);
  const int eye = std::clamp(int(std::floor((scanner.z() - z0) / config.layer_m)), 0, m.layers - 1);
  std::vector<std::uint8_t> occupied(cells, 0), sight(cells, 0), all_empty(cells, 1),
      all_unknown(cells, 1);
  for (std::size_t c = 0; c < cells; ++c) {
    for (int layer = 0; layer < m.layers; ++layer) {
      const VoxelState v = m.at(layer, int(c));
      if (v != m.at(0, int(c))) m.conflicted[c] = 1;
      if (layer >= body) continue;
      if (v == VoxelState::kOccupied) occupied[c] = 1;
      if (v != VoxelState::kEmpty) all_empty[c] = 0;
      if (v != VoxelState::kUnknown) all_unknown[c] = 0;
    }
    sight[c] = m.at(eye, int(c)) == VoxelState::kOccupied;
  }
  // Blocked: cells whose centre lies within the robot's radius of an occupied cell's surface,
  // the mean position of the points in its occupied body layers (not the cell's centre: a wall
  // lying on a cell edge dithers between the cells either side, and growing from their centres
  // would narrow a door by up to a cell each side).
  m.blocked.assign(cells, 0);
  const double r2 = config.robot_radius_m * config.robot_radius_m;
  const int grow = int(std::ceil(config.robot_radius_m / config.cell_m)) + 1;
  for (int y = 0; y < m.size; ++y)
    for (int x = 0; x < m.size; ++x) {
      const std::size_t c = std::size_t(y * m.size + x);
      if (!occupied[c]) continue;
      double n = 0.0, ox = 0.0, oy = 0.0;
      for (int layer = 0; layer < body; ++layer) {
        const std::size_t k = std::size_t(layer) * cells + c;
        if (m.state[k] != VoxelState::kOccupied) continue;
        n += count_[k];
        ox += double(offset_x_[k]);
        oy += double(offset_y_[k]);
      }
      const Eigen::Vector2d surface(x + ox / n, y + oy / n);  // in cells; n >= 1 when occupied
      for (int gy = std::max(0, y - grow); gy <= std::min(m.size - 1, y + grow); ++gy)
        for (int gx = std::max(0, x - grow); gx <= std::min(m.size - 1, x + grow); ++gx)
          if ((Eigen::Vector2d(gx + 0.5, gy + 0.5) - surface).squaredNorm() * config.cell_m *
                  config.cell_m <=
              r2)
            m.blocked[std::size_t(gy * m.size + gx)] = 1;
    }

  // Motion: flood fill from the scanner's cell through free cells.
  m.motion.assign(cells, Motion::kImmovable);
  std::deque<int> queue;
  if (m.scanner_cell >= 0 && !m.blocked[std::size_t(m.scanner_cell)]) {
    m.motion[std::size_t(m.scanner_cell)] = Motion::kMovable;
    queue.push_back(m.scanner_cell);
  }
  while (!queue.empty()) {
    const int c = queue.front();
    queue.pop_front();
    const int x = c % m.size, y = c / m.size;
    const int next[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
    for (const auto& n : next) {
      if (n[0] < 0 || n[1] < 0 || n[0] >= m.size || n[1] >= m.size) continue;
      const int k = n[1] * m.size + n[0];
      const std::size_t ku = std::size_t(k);
      if (m.motion[ku] != Motion::kImmovable || m.blocked[ku]) continue;
      if (all_empty[ku]) {
        m.motion[ku] = Motion::kMovable;
        queue.push_back(k);
      } else if (all_unknown[ku] || (m.conflicted[ku] && !occupied[ku])) {
        m.motion[ku] = Motion::kPossiblyMovable;  // reached, not entered further
      }
    }
  }
  // The scanner's own cell counts as movable even where the robot's body made it look blocked.
  if (m.scanner_cell >= 0) m.motion[std::size_t(m.scanner_cell)] = Motion::kMovable;

  // HAC, CAC and S by virtual lines from each candidate cell (a cell's unknown layers counted
  // once, so that a line costs one look-up per cell it passes).
  std::vector<std::uint16_t> unknown(cells, 0);
  for (std::size_t c = 0; c < cells; ++c)
    for (int layer = 0; layer < m.layers; ++layer)
      unknown[c] = std::uint16_t(unknown[c] + (m.at(layer, int(c)) == VoxelState::kUnknown));
  m.hac.assign(cells, 0.0f);
  m.cac.assign(cells, 0.0f);
  m.coverage.assign(cells, 0.0f);
  const int stride = std::max(1, config.candidate_stride);
  const int lines = std::max(4, config.virtual_lines);
  // A line's length in cells: the reliable range, or across the whole map.
  const double reach = config.line_range_m > 0.0
                           ? std::min(double(m.size), config.line_range_m / config.cell_m)
                           : double(m.size);
  for (int y = 0; y < m.size; y += stride)
    for (int x = 0; x < m.size; x += stride) {
      const int c = y * m.size + x;
      const double mv = m.motion_value(c);
      if (mv <= 0.0) continue;
      double hac = 0.0, cac = 0.0;
      const Eigen::Vector3d from(x + 0.5, y + 0.5, 0.5);
      for (int l = 0; l < lines; ++l) {
        const double a = 2.0 * std::numbers::pi * l / lines;
        const Eigen::Vector3d to = from + reach * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
        traverse(from, to, [&](const Eigen::Vector3i& w) {
          if (w.x() < 0 || w.y() < 0 || w.x() >= m.size || w.y() >= m.size) return false;
          const int k = w.y() * m.size + w.x();
          if (sight[std::size_t(k)]) return false;
          hac += unknown[std::size_t(k)];
          cac += m.conflicted[std::size_t(k)];
          return true;
        });
      }
      m.hac[std::size_t(c)] = float(hac);
      m.cac[std::size_t(c)] = float(cac);
      m.coverage[std::size_t(c)] = float(mv * (hac + config.beta * cac));
    }
  return m;
}

}  // namespace yawscan::core::reconstruct
