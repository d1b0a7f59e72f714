// The mobility module's map (paper 000 §2, §6.2): the hexahedral maps of every registered scan
// merged into one world-fixed 2D grid — blocked where any scan had an occupied cell within the
// robot's radius, free where any scan found the cell movable and none blocked it or where the
// robot stood or drove, unsure where a scan only reached it (possibly movable), unseen
// otherwise. On it: a shortest path (A*, 8
// neighbours, no corner cutting, a cost for passing close to blocked cells) on free cells to a
// goal, and the nearest frontier (a free cell beside unseen space; Yamauchi's baseline for the
// planner of next_position.hpp). Pure.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "yawscan/core/reconstruct/hex_map.hpp"

namespace yawscan::core::reconstruct {

enum class GridCell : std::uint8_t { kUnseen = 0, kUnsure = 1, kFree = 2, kBlocked = 3 };

struct PathConfig {
  double goal_tolerance_m = 0.4;  // an unsure or blocked goal: stop at a free cell this close
  double clearance_m = 0.3;       // passing within this of a blocked cell costs ...
  double clearance_cost = 2.0;    // ... up to this much extra per metre
};

struct FrontierConfig {
  int min_cells = 4;             // frontier cells within 2 cells of the candidate
  double min_distance_m = 1.0;   // no frontier closer than this to the robot
  double repeat_radius_m = 1.0;  // nor this close to an earlier scanning position
};

class MotionGrid {
 public:
  MotionGrid(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double cell_m);

  void merge(const HexMap& map);
  // The robot stood here (its footprint is free, whatever the scans say, now and later).
  void mark_free(const Eigen::Vector2d& p, double radius_m);
  // The robot's centre drove from a to b: the cells it crossed (4-connected) are free for good.
  void mark_track(const Eigen::Vector2d& a, const Eigen::Vector2d& b);

  // A copy with every cell within radius_m of `points` blocked: what the sonar saw in the way,
  // for planning round it once (people move on; the grid itself keeps what the scans say).
  MotionGrid with_obstacles(const std::vector<Eigen::Vector2d>& points, double radius_m) const;

  // Waypoints from `from` to `to` (both included; straightened where the line between two
  // waypoints stays on free cells as far from blocked ones as the search's cells it replaces),
  // or none when no path exists. The path ends at the goal or at
  // the first free cell within goal_tolerance_m of it; it crosses free cells only and enters the
  // goal's cell only when that is not blocked. The far sides of obstacles no scan has seen are
  // not known: the sonar's job while driving.
  std::optional<std::vector<Eigen::Vector2d>> path(const Eigen::Vector2d& from,
                                                   const Eigen::Vector2d& to,
                                                   const PathConfig& config = {}) const;
  // Path lengths from `from` to every cell over free cells (8 neighbours, no corner cutting, no
  // clearance cost); infinity where no path leads.
  std::vector<float> distances(const Eigen::Vector2d& from) const;
  // The path length to `to` by `field` (distances()): that of the best free cell within
  // `tolerance_m` of it (its own included) plus the gap, as path() ends; infinity when none.
  double travel(const std::vector<float>& field, const Eigen::Vector2d& to,
                double tolerance_m) const;
  // The nearest frontier by path length, excluding positions near `visited`.
  std::optional<Eigen::Vector2d> nearest_frontier(const Eigen::Vector2d& from,
                                                  const std::vector<Eigen::Vector2d>& visited,
                                                  const FrontierConfig& config = {}) const;
  // Whether the straight segment stays on free cells.
  bool line_free(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;

  int width() const { return width_; }
  int height() const { return height_; }
  double cell_m() const { return cell_m_; }
  const Eigen::Vector2d& origin() const { return origin_; }
  GridCell at(int x, int y) const { return cells_[std::size_t(y * width_ + x)]; }
  int cell_of(const Eigen::Vector2d& p) const;  // -1 outside
  Eigen::Vector2d centre(int cell) const;
  std::size_t count(GridCell state) const;

 private:
  bool passable(int cell) const { return cells_[std::size_t(cell)] == GridCell::kFree; }
  void set_driven(int cell);  // free for good
  Eigen::Vector2d origin_;
  double cell_m_;
  int width_, height_;
  std::vector<GridCell> cells_;
  std::vector<std::uint8_t> driven_;  // marked free by the robot's presence: merges keep them
};

}  // namespace yawscan::core::reconstruct
