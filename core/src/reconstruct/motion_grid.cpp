#include "yawscan/core/reconstruct/motion_grid.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <queue>

namespace yawscan::core::reconstruct {

MotionGrid::MotionGrid(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double cell_m)
    : origin_(min),
      cell_m_(cell_m),
      width_(std::max(1, int(std::ceil((max.x() - min.x()) / cell_m)))),
      height_(std::max(1, int(std::ceil((max.y() - min.y()) / cell_m)))),
      cells_(std::size_t(width_) * std::size_t(height_), GridCell::kUnseen),
      driven_(cells_.size(), 0) {}

int MotionGrid::cell_of(const Eigen::Vector2d& p) const {
  const double fx = std::floor((p.x() - origin_.x()) / cell_m_),
               fy = std::floor((p.y() - origin_.y()) / cell_m_);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < double(width_) && fy < double(height_))) return -1;
  return int(fy) * width_ + int(fx);
}

Eigen::Vector2d MotionGrid::centre(int cell) const {
  return origin_ + cell_m_ * Eigen::Vector2d(cell % width_ + 0.5, cell / width_ + 0.5);
}

std::size_t MotionGrid::count(GridCell state) const {
  return std::size_t(std::count(cells_.begin(), cells_.end(), state));
}

void MotionGrid::merge(const HexMap& map) {
  for (std::size_t k = 0; k < cells_.size(); ++k) {
    const int h = map.cell_of(centre(int(k)).x(), centre(int(k)).y());
    if (h < 0) continue;
    const std::size_t j = std::size_t(h);
    GridCell& g = cells_[k];
    if (driven_[k]) continue;
    if (map.blocked[j]) {
      g = GridCell::kBlocked;
    } else if (g == GridCell::kBlocked) {
      continue;
    } else if (map.motion[j] == Motion::kMovable) {
      g = GridCell::kFree;
    } else if (map.motion[j] == Motion::kPossiblyMovable && g == GridCell::kUnseen) {
      g = GridCell::kUnsure;
    }
  }
}

void MotionGrid::mark_free(const Eigen::Vector2d& p, double radius_m) {
  const int r = int(std::ceil(radius_m / cell_m_));
  const int c = cell_of(p);
  if (c < 0) return;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      const int x = c % width_ + dx, y = c / width_ + dy;
      if (x < 0 || y < 0 || x >= width_ || y >= height_ || dx * dx + dy * dy > r * r) continue;
      set_driven(y * width_ + x);
    }
}

MotionGrid MotionGrid::with_obstacles(const std::vector<Eigen::Vector2d>& points,
                                      double radius_m) const {
  MotionGrid g = *this;
  const int r = int(std::ceil(radius_m / cell_m_));
  for (const Eigen::Vector2d& p : points) {
    const int c = cell_of(p);
    if (c < 0) continue;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const int x = c % width_ + dx, y = c / width_ + dy;
        if (x < 0 || y < 0 || x >= width_ || y >= height_) continue;
        const int cell = y * width_ + x;
        if ((centre(cell) - p).norm() <= radius_m) g.cells_[std::size_t(cell)] = GridCell::kBlocked;
      }
  }
  return g;
}

void MotionGrid::set_driven(int cell) {
  cells_[std::size_t(cell)] = GridCell::kFree;
  driven_[std::size_t(cell)] = 1;
}

void MotionGrid::mark_track(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const int steps = std::max(1, int(std::ceil((b - a).norm() / (0.25 * cell_m_))));
  int last = -1;
  for (int i = 0; i <= steps; ++i) {
    const int c = cell_of(a + (b - a) * (double(i) / steps));
    if (c < 0) {
      last = -1;
      continue;
    }
    // A diagonal step between samples: the cell beside it too, so that the track stays 4-connected.
    if (last >= 0 && c % width_ != last % width_ && c / width_ != last / width_)
      set_driven((c / width_) * width_ + last % width_);
    set_driven(c);
    last = c;
  }
}

bool MotionGrid::line_free(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  const double len = (b - a).norm();
  const int steps = std::max(1, int(std::ceil(len / (0.25 * cell_m_))));
  for (int i = 0; i <= steps; ++i) {
    const int c = cell_of(a + (b - a) * (double(i) / steps));
    if (c < 0 || !passable(c)) return false;
  }
  return true;
}

std::optional<std::vector<Eigen::Vector2d>> MotionGrid::path(const Eigen::Vector2d& from,
                                                             const Eigen::Vector2d& to,
                                                             const PathConfig& config) const {
  const int start = cell_of(from), goal = cell_of(to);
  if (start < 0 || goal < 0) return std::nullopt;
  const std::size_t n = cells_.size();
  // Clearance: the distance (in cells, capped) to the nearest blocked cell, by a BFS.
  const int cap = std::max(1, int(std::ceil(config.clearance_m / cell_m_)));
  std::vector<int> clear(n, cap);
  std::deque<int> q;
  for (std::size_t k = 0; k < n; ++k)
    if (cells_[k] == GridCell::kBlocked) {
      clear[k] = 0;
      q.push_back(int(k));
    }
  while (!q.empty()) {
    const int c = q.front();
    q.pop_front();
    const int x = c % width_, y = c / width_;
    const int nb[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
    for (const auto& v : nb) {
      if (v[0] < 0 || v[1] < 0 || v[0] >= width_ || v[1] >= height_) continue;
      const int k = v[1] * width_ + v[0];
      if (clear[std::size_t(k)] > clear[std::size_t(c)] + 1) {
        clear[std::size_t(k)] = clear[std::size_t(c)] + 1;
        q.push_back(k);
      }
    }
  }
  const double tol2 = config.goal_tolerance_m * config.goal_tolerance_m;
  auto is_goal = [&](int c) {
    return c == goal || (passable(c) && (centre(c) - to).squaredNorm() <= tol2);
  };
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> g(n, inf);
  std::vector<int> parent(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  auto h = [&](int c) {
    const double dx = std::abs(double(c % width_ - goal % width_)),
                 dy = std::abs(double(c / width_ - goal / width_));
    return cell_m_ * (std::max(dx, dy) + (std::sqrt(2.0) - 1.0) * std::min(dx, dy));
  };
  g[std::size_t(start)] = 0.0;
  open.push({h(start), start});
  int reached = -1;
  while (!open.empty()) {
    const auto [f, c] = open.top();
    open.pop();
    if (f > g[std::size_t(c)] + h(c) + 1e-9) continue;
    if (is_goal(c)) {
      reached = c;
      break;
    }
    const int x = c % width_, y = c / width_;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= width_ || ny >= height_) continue;
        const int k = ny * width_ + nx;
        // Free cells only; the goal itself may be unsure (unseen floor the plan wants to look
        // from), never blocked.
        if (!passable(k) && !(k == goal && cells_[std::size_t(k)] != GridCell::kBlocked)) continue;
        if (dx != 0 && dy != 0 && (!passable(y * width_ + nx) || !passable(ny * width_ + x)))
          continue;  // no corner cutting
        if (k == goal && !passable(k) && !passable(c)) continue;
        const double step = cell_m_ * ((dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0);
        const double near = 1.0 - double(clear[std::size_t(k)]) / cap;
        const double cost = g[std::size_t(c)] + step * (1.0 + config.clearance_cost * near);
        if (cost < g[std::size_t(k)]) {
          g[std::size_t(k)] = cost;
          parent[std::size_t(k)] = c;
          open.push({cost + h(k), k});
        }
      }
  }
  if (reached < 0) return std::nullopt;
  std::vector<int> chain;
  for (int c = reached; c >= 0; c = parent[std::size_t(c)]) chain.push_back(c);
  std::reverse(chain.begin(), chain.end());
  if (chain.size() == 1) chain.push_back(chain.front());  // start and goal share a cell
  std::vector<Eigen::Vector2d> cells;
  for (const int c : chain) cells.push_back(centre(c));
  cells.front() = from;
  if (reached == goal) cells.back() = to;
  // Straighten: from each kept waypoint, jump to the farthest one in free line of sight that keeps
  // the clearance the cells it replaces keep (the search centres the way through a door; a line
  // hugging its jamb would not).
  const auto clear_along = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const int steps = std::max(1, int(std::ceil((b - a).norm() / (0.25 * cell_m_))));
    int least = cap;
    for (int k = 0; k <= steps; ++k) {
      const int c = cell_of(a + (b - a) * (double(k) / steps));
      if (c < 0 || !passable(c)) return -1;
      least = std::min(least, clear[std::size_t(c)]);
    }
    return least;
  };
  std::vector<Eigen::Vector2d> out{cells.front()};
  std::vector<int> kept(cells.size());  // the least clearance of the cells from i to j
  std::size_t i = 0;
  while (i + 1 < cells.size()) {
    kept[i] = clear[std::size_t(chain[i])];
    for (std::size_t k = i + 1; k < cells.size(); ++k)
      kept[k] = std::min(kept[k - 1], clear[std::size_t(chain[k])]);
    std::size_t j = cells.size() - 1;
    while (j > i + 1 && clear_along(cells[i], cells[j]) < kept[j]) --j;
    out.push_back(cells[j]);
    i = j;
  }
  return out;
}

std::vector<float> MotionGrid::distances(const Eigen::Vector2d& from) const {
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> d(cells_.size(), inf);
  const int start = cell_of(from);
  if (start < 0) return d;
  // Dijkstra over free cells (8 neighbours, no corner cutting, as the paths).
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  d[std::size_t(start)] = 0.0f;
  open.push({0.0f, start});
  const float diagonal = float(cell_m_ * std::sqrt(2.0)), straight = float(cell_m_);
  while (!open.empty()) {
    const auto [dist, c] = open.top();
    open.pop();
    if (dist > d[std::size_t(c)]) continue;
    const int x = c % width_, y = c / width_;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= width_ || ny >= height_) continue;
        const int k = ny * width_ + nx;
        if (!passable(k)) continue;
        if (dx != 0 && dy != 0 && (!passable(y * width_ + nx) || !passable(ny * width_ + x)))
          continue;
        const float nd = dist + ((dx != 0 && dy != 0) ? diagonal : straight);
        if (nd < d[std::size_t(k)]) {
          d[std::size_t(k)] = nd;
          open.push({nd, k});
        }
      }
  }
  return d;
}

double MotionGrid::travel(const std::vector<float>& field, const Eigen::Vector2d& to,
                          double tolerance_m) const {
  double best = std::numeric_limits<double>::infinity();
  const int c = cell_of(to);
  if (c < 0 || field.size() != cells_.size()) return best;
  // As path() ends: at the best free cell within the tolerance (the goal's own, when free and
  // reached, among them), plus the gap.
  const int reach = int(std::ceil(tolerance_m / cell_m_));
  const int x = c % width_, y = c / width_;
  for (int dy = -reach; dy <= reach; ++dy)
    for (int dx = -reach; dx <= reach; ++dx) {
      const int nx = x + dx, ny = y + dy;
      if (nx < 0 || ny < 0 || nx >= width_ || ny >= height_) continue;
      const int k = ny * width_ + nx;
      const double gap = (centre(k) - to).norm();
      if (!passable(k) || gap > tolerance_m) continue;
      best = std::min(best, double(field[std::size_t(k)]) + gap);
    }
  return best;
}

std::optional<Eigen::Vector2d> MotionGrid::nearest_frontier(
    const Eigen::Vector2d& from, const std::vector<Eigen::Vector2d>& visited,
    const FrontierConfig& config) const {
  auto frontier = [&](int c) {
    if (!passable(c)) return false;
    const int x = c % width_, y = c / width_;
    const int nb[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
    for (const auto& v : nb) {
      if (v[0] < 0 || v[1] < 0 || v[0] >= width_ || v[1] >= height_) continue;
      const GridCell s = cells_[std::size_t(v[1] * width_ + v[0])];
      if (s == GridCell::kUnseen || s == GridCell::kUnsure) return true;
    }
    return false;
  };
  const double min2 = config.min_distance_m * config.min_distance_m;
  const double rep2 = config.repeat_radius_m * config.repeat_radius_m;
  // The qualifying frontier cell nearest by path length (ties: the lower cell index).
  const std::vector<float> d = distances(from);
  int best = -1;
  for (int c = 0; c < int(cells_.size()); ++c) {
    if (!std::isfinite(d[std::size_t(c)]) ||
        (best >= 0 && d[std::size_t(c)] >= d[std::size_t(best)]))
      continue;
    const Eigen::Vector2d p = centre(c);
    if (!frontier(c) || (p - from).squaredNorm() < min2) continue;
    int around = 0;
    const int x = c % width_, y = c / width_;
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if (nx >= 0 && ny >= 0 && nx < width_ && ny < height_ && frontier(ny * width_ + nx))
          ++around;
      }
    bool near_visited = false;
    for (const Eigen::Vector2d& v : visited) near_visited |= (v - p).squaredNorm() < rep2;
    if (around >= config.min_cells && !near_visited) best = c;
  }
  if (best < 0) return std::nullopt;
  return centre(best);
}

}  // namespace yawscan::core::reconstruct
