// The next scanning position (paper 000 §4.2) and the rules of §6.2. The paper names the reliable
// range weight R(r) and equations 3 and 4 without their forms; ours (docs/reconstruction.md):
//  * R(r) = range reliability × overlap reliability. Range: 1 up to `reliable_range_m`, falling
//    as a raised cosine to 0 at `max_range_m` (the beams spread and the points thin out). Overlap:
//    0 at the scanner, rising as a raised cosine to 1 at `overlap_full_m` (a position that close
//    sees the same surfaces from the same direction: more noise, not more model).
//  * Equation 3: E(c) = k · R(r(c)) · S(c) · w(d(c)), r the range from the scanner, d the way the
//    robot drives there (`Travel`: the mobility grid's path length; else the straight line),
//    w(d) = scan_cost_m / (d + scan_cost_m) (the gain per time), k = 1 / the maximum of the rest
//    (E in [0, 1]; the gain itself, R·S, is what the rules compare with `min_gain`, or with
//    `explore_gain` while exploring).
//  * Equation 4: E(c) = eq. 3 · f(θ(c)), f the current node's connection function:
//    f(θ) = closed_weight + (1 − closed_weight) · Σ_open w(θ − θ_t), w the triangle of half-width
//    45° about each of the 8 tree directions θ_t = t · 45° (a partition of unity over open trees).
// The topological map holds one node per registered scanning position with 8 direction trees; a
// tree is open at creation when its 45° sector holds a candidate with gain R·S >= min_gain; it is
// erased by registered data: when a later scan is made in its sector within `erase_reach_m`, or
// when every candidate it keeps lies within `repeat_radius_m` of a node or was seen by a later scan
// with less than min_gain left. §6.2: when the best position nearly repeats an earlier node, take
// the second best; when there is none, go back to the node with the nearest open tree (by `Travel`
// where given) and take its candidate; stop when no tree is left open. Pure; its verbs `add_scan`
// and `next`.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "yawscan/core/reconstruct/hex_map.hpp"

namespace yawscan::core::reconstruct {

enum class GoBack : std::uint8_t { kNearest, kGainPerWay, kWhenWorthMore };

struct PlannerConfig {
  double reliable_range_m = 6.0;  // range reliability 1 up to here ...
  double max_range_m = 12.0;      // ... and 0 from here
  double overlap_full_m = 2.0;    // overlap reliability rises from 0 at 0 m to 1 here
  double closed_weight = 0.1;     // f(θ) towards erased trees
  double min_gain = 150.0;        // R·S (unknown voxels + β conflicted cells) worth a scan
  double repeat_radius_m = 1.0;   // a position this close to a node repeats it
  double erase_reach_m = 4.0;     // a later scan this close in a tree's sector erases the tree
  int candidates_per_tree = 6;    // kept per tree for going back (best first, spread apart)
  // Equation 3's cost: a position d away (driven) costs the drive there plus a scan, which takes
  // as long as driving `scan_cost_m` (19.2 s at 0.3 m/s); E weighs R·S by
  // scan_cost_m / (d + scan_cost_m), the gain per time. 0: E is R·S alone.
  double scan_cost_m = 6.0;
  // > 0: E weighs R·S by exp(−way_decay_per_m · d) instead (NBVP's gain·e^(−λ·cost)).
  double way_decay_per_m = 0.0;
  // Going back from a dead end: to the nearest kept candidate (§6.2's rule, kNearest), or to the
  // one whose gain now (the latest map's S near it times R from its node) weighed by the way
  // there, as equation 3 weighs a position, is largest (kGainPerWay); kWhenWorthMore also goes
  // back so before the current node's best when that is worth more per way.
  GoBack go_back = GoBack::kNearest;
  // Ranking positions, a gain counts at most this much (0: no limit).
  double gain_saturation = 0.0;
  // Exploration before detail (0: off): while a position with at least this gain is left — in
  // the current node's open trees, or kept by an earlier node's open tree with that gain now (the
  // kept gain where the latest map does not see it), and reachable — the rules pass over
  // positions with less, as if it were min_gain; the trees stay open at min_gain for later.
  double explore_gain = 0.0;
};

// R(r) and its two factors.
double range_reliability(double r, const PlannerConfig& c);
double overlap_reliability(double r, const PlannerConfig& c);
double reliable_range_weight(double r, const PlannerConfig& c);
// Equation 3's weight of the way there, `driven_m` long: scan_cost_m / (driven_m + scan_cost_m)
// (1 when scan_cost_m is 0), or exp(−way_decay_per_m · driven_m) where that is set.
double range_cost_weight(double driven_m, const PlannerConfig& c);

struct Candidate {
  Eigen::Vector2d position{0, 0};
  double gain = 0.0;  // R·S
};

struct ScanNode {
  Eigen::Vector2d position{0, 0};
  std::array<bool, 8> open{};  // tree t points at t · 45°
  std::array<std::vector<Candidate>, 8> candidates;
};

enum class Decision : std::uint8_t { kBest, kSecondBest, kGoBack, kStop };
const char* to_string(Decision d);

struct Plan {
  Decision decision = Decision::kStop;
  Eigen::Vector2d target{0, 0};
  // Eq. 4's E at the target; kGoBack: the kept candidate's gain (kNearest) or its gain now per
  // way (kGainPerWay, kWhenWorthMore; 0 where no path reaches it).
  double score = 0.0;
  double gain = 0.0;  // R·S at the target
  int node = -1;      // the node whose tree the target comes from
  int tree = -1;
  bool exploring = false;  // explore_gain was the least gain worth a scan
};

// How far the robot drives to a position (the mobility grid's path length; infinity: no path).
// Empty: the straight line from the scanner.
using Travel = std::function<double(const Eigen::Vector2d&)>;

// Scores of every cell of `map` by equation 3 (connection = nullptr) or 4; the range cost's r is
// `travel`'s where given (R(r) stays the scanner's range), and a cell no path reaches scores 0.
std::vector<float> position_scores(const HexMap& map, const PlannerConfig& config,
                                   const ScanNode* connection, const Travel& travel = {});

class TopologicalMap {
 public:
  explicit TopologicalMap(PlannerConfig config = {}) : config_(config) {}

  // Adds the scan just registered (its hexahedral map, at its scanner's cell): a new node, and
  // the erasure of earlier trees by its data.
  void add_scan(const HexMap& map);
  // The next position from the latest node, whose scan `map` is (§4.2 and §6.2).
  Plan next(const HexMap& map, const Travel& travel = {}) const;
  // The target cannot be reached: never propose it (or a position near it) again.
  void reject(const Eigen::Vector2d& target);

  const std::vector<ScanNode>& nodes() const { return nodes_; }
  int open_trees() const;
  const PlannerConfig& config() const { return config_; }

 private:
  Plan go_back(const HexMap& map, const Eigen::Vector2d& here, const Travel& travel,
               double floor) const;
  double gain_floor(const HexMap& map, const std::vector<float>& e, const Travel& travel) const;
  bool repeats(const Eigen::Vector2d& p) const;
  void forget_candidates_near(const Eigen::Vector2d& p);
  PlannerConfig config_;
  std::vector<ScanNode> nodes_;
  std::vector<Eigen::Vector2d> rejected_;
};

// The direction tree (0..7) whose sector holds direction `d`.
int tree_of(const Eigen::Vector2d& d);

}  // namespace yawscan::core::reconstruct
