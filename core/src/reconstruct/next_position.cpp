#include "yawscan/core/reconstruct/next_position.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace yawscan::core::reconstruct {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kSector = kPi / 4.0;  // 45 deg between trees

// 0 at a, 1 at b, a raised cosine in between.
double rise(double x, double a, double b) {
  if (x <= a) return 0.0;
  if (x >= b) return 1.0;
  return 0.5 - 0.5 * std::cos(kPi * (x - a) / (b - a));
}

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

// What a gain is worth in ranking positions: the gain, at most gain_saturation where set.
double worth(double gain, const PlannerConfig& c) {
  return c.gain_saturation > 0.0 ? std::min(gain, c.gain_saturation) : gain;
}

// f(θ) of a node: the open trees' triangles, at least closed_weight.
double connection(const ScanNode& node, double theta, const PlannerConfig& c) {
  double open = 0.0;
  for (int t = 0; t < 8; ++t) {
    if (!node.open[std::size_t(t)]) continue;
    open += std::max(0.0, 1.0 - std::abs(wrap(theta - t * kSector)) / kSector);
  }
  return c.closed_weight + (1.0 - c.closed_weight) * std::min(1.0, open);
}

// A kept candidate's gain by the latest map: R(r) from its node times the best S within a few
// cells (S is computed on every `stride`-th cell only); `seen` false where the map's robot cannot
// reach it (the map says nothing new about it then).
double gain_now(const HexMap& map, const Candidate& k, const Eigen::Vector2d& node,
                const PlannerConfig& c, bool* seen) {
  *seen = false;
  const int cell = map.cell_of(k.position.x(), k.position.y());
  if (cell < 0) return 0.0;
  const int x0 = cell % map.size, y0 = cell / map.size;
  double s = -1.0;
  for (int dy = -3; dy <= 3; ++dy)
    for (int dx = -3; dx <= 3; ++dx) {
      const int x = x0 + dx, y = y0 + dy;
      if (x < 0 || y < 0 || x >= map.size || y >= map.size) continue;
      const std::size_t j = std::size_t(y * map.size + x);
      if (map.motion[j] != Motion::kImmovable) s = std::max(s, double(map.coverage[j]));
    }
  if (s < 0.0) return 0.0;
  *seen = true;
  return s * reliable_range_weight((k.position - node).norm(), c);
}

// Kept candidates' gain now where the latest map sees them, else the gain they were kept with.
double kept_gain(const HexMap& map, const Candidate& k, const Eigen::Vector2d& node,
                 const PlannerConfig& c) {
  bool seen = false;
  const double g = gain_now(map, k, node, c, &seen);
  return seen ? g : k.gain;
}

}  // namespace

double range_reliability(double r, const PlannerConfig& c) {
  return 1.0 - rise(r, c.reliable_range_m, c.max_range_m);
}

double overlap_reliability(double r, const PlannerConfig& c) {
  return rise(r, 0.0, c.overlap_full_m);
}

double reliable_range_weight(double r, const PlannerConfig& c) {
  return range_reliability(r, c) * overlap_reliability(r, c);
}

double range_cost_weight(double driven_m, const PlannerConfig& c) {
  if (c.way_decay_per_m > 0.0) return std::exp(-c.way_decay_per_m * std::max(0.0, driven_m));
  return c.scan_cost_m > 0.0 ? c.scan_cost_m / (std::max(0.0, driven_m) + c.scan_cost_m) : 1.0;
}

const char* to_string(Decision d) {
  switch (d) {
    case Decision::kBest:
      return "best";
    case Decision::kSecondBest:
      return "second_best";
    case Decision::kGoBack:
      return "go_back";
    default:
      return "stop";
  }
}

int tree_of(const Eigen::Vector2d& d) {
  const double a = std::atan2(d.y(), d.x());
  const int t = int(std::lround(a / kSector));
  return ((t % 8) + 8) % 8;
}

std::vector<float> position_scores(const HexMap& map, const PlannerConfig& config,
                                   const ScanNode* node, const Travel& travel) {
  std::vector<float> e(map.coverage.size(), 0.0f);
  if (map.scanner_cell < 0) return e;
  const Eigen::Vector2d here = map.centre(map.scanner_cell);
  // Equation 3 unnormalised, then k = 1 / its maximum; equation 4 weighs it by f(θ).
  double e_max = 0.0;
  for (std::size_t c = 0; c < e.size(); ++c) {
    if (map.coverage[c] <= 0.0f) continue;
    const Eigen::Vector2d p = map.centre(int(c));
    const double r = (p - here).norm();
    const double reliable = reliable_range_weight(r, config);
    if (reliable <= 0.0) continue;
    const double driven = travel ? travel(p) : r;
    if (!std::isfinite(driven)) continue;
    const double w = range_cost_weight(driven, config);
    const double v = config.gain_saturation > 0.0
                         ? worth(reliable * double(map.coverage[c]), config) * w
                         : reliable * w * double(map.coverage[c]);
    e[c] = float(v);
    e_max = std::max(e_max, v);
  }
  if (e_max <= 0.0) return std::vector<float>(e.size(), 0.0f);
  for (std::size_t c = 0; c < e.size(); ++c) {
    if (e[c] <= 0.0f) continue;
    const Eigen::Vector2d d = map.centre(int(c)) - here;
    double v = double(e[c]) / e_max;
    if (node) v *= connection(*node, std::atan2(d.y(), d.x()), config);
    e[c] = float(v);
  }
  return e;
}

bool TopologicalMap::repeats(const Eigen::Vector2d& p) const {
  const double r2 = config_.repeat_radius_m * config_.repeat_radius_m;
  for (const ScanNode& n : nodes_)
    if ((n.position - p).squaredNorm() < r2) return true;
  for (const Eigen::Vector2d& q : rejected_)
    if ((q - p).squaredNorm() < r2) return true;
  return false;
}

void TopologicalMap::forget_candidates_near(const Eigen::Vector2d& p) {
  const double r2 = config_.repeat_radius_m * config_.repeat_radius_m;
  for (ScanNode& n : nodes_)
    for (int t = 0; t < 8; ++t) {
      auto& kept = n.candidates[std::size_t(t)];
      std::erase_if(kept, [&](const Candidate& k) { return (k.position - p).squaredNorm() < r2; });
      if (kept.empty()) n.open[std::size_t(t)] = false;
    }
}

void TopologicalMap::add_scan(const HexMap& map) {
  if (map.scanner_cell < 0) return;  // the scanner outside its own map: nothing to add
  const Eigen::Vector2d here = map.centre(map.scanner_cell);
  // Registered data erase the earlier nodes' trees: the direction scanned from here, and every
  // kept candidate this scan shows with too little left to see.
  for (ScanNode& n : nodes_) {
    const Eigen::Vector2d d = here - n.position;
    if (d.norm() <= config_.erase_reach_m && d.norm() > 1e-9) {
      const int t = tree_of(d);
      n.open[std::size_t(t)] = false;
      n.candidates[std::size_t(t)].clear();
    }
    for (int t = 0; t < 8; ++t) {
      auto& kept = n.candidates[std::size_t(t)];
      std::erase_if(kept, [&](const Candidate& k) {
        bool seen = false;
        const double g = gain_now(map, k, n.position, config_, &seen);
        return (seen && g < config_.min_gain) ||
               (k.position - here).norm() < config_.repeat_radius_m;
      });
      if (kept.empty()) n.open[std::size_t(t)] = false;
    }
  }

  ScanNode node;
  node.position = here;
  // Candidates per sector, best first, kept apart by the repeat radius.
  struct Cell {
    double gain;
    Eigen::Vector2d p;
  };
  std::array<std::vector<Cell>, 8> sector;
  for (std::size_t c = 0; c < map.coverage.size(); ++c) {
    if (map.coverage[c] <= 0.0f) continue;
    const Eigen::Vector2d p = map.centre(int(c));
    const double g = reliable_range_weight((p - here).norm(), config_) * double(map.coverage[c]);
    if (g < config_.min_gain) continue;
    sector[std::size_t(tree_of(p - here))].push_back({g, p});
  }
  nodes_.push_back(node);  // so that its own position counts as repeated
  ScanNode& added = nodes_.back();
  for (int t = 0; t < 8; ++t) {
    auto& cells = sector[std::size_t(t)];
    std::sort(cells.begin(), cells.end(), [](const Cell& a, const Cell& b) {
      return a.gain > b.gain ||
             (a.gain == b.gain && (a.p.x() < b.p.x() || (a.p.x() == b.p.x() && a.p.y() < b.p.y())));
    });
    auto& kept = added.candidates[std::size_t(t)];
    for (const Cell& c : cells) {
      if (int(kept.size()) >= config_.candidates_per_tree) break;
      if (repeats(c.p)) continue;
      bool apart = true;
      for (const Candidate& k : kept)
        apart = apart && (k.position - c.p).norm() >= config_.repeat_radius_m;
      if (apart) kept.push_back({c.p, c.gain});
    }
    added.open[std::size_t(t)] = !kept.empty();
  }
  // The connection back: the directions towards earlier nodes close by were scanned from there.
  for (std::size_t i = 0; i + 1 < nodes_.size(); ++i) {
    const Eigen::Vector2d d = nodes_[i].position - here;
    if (d.norm() <= config_.erase_reach_m && d.norm() > 1e-9) {
      const int t = tree_of(d);
      added.open[std::size_t(t)] = false;
      added.candidates[std::size_t(t)].clear();
    }
  }
}

Plan TopologicalMap::next(const HexMap& map, const Travel& travel) const {
  Plan plan;
  if (nodes_.empty() || map.scanner_cell < 0) return plan;
  const ScanNode& current = nodes_.back();
  const Eigen::Vector2d here = current.position;
  // Equation 4 over the current scan; the best cell in an open tree that does not repeat.
  const std::vector<float> e = position_scores(map, config_, &current, travel);
  const double floor = gain_floor(map, e, travel);
  plan.exploring = floor > config_.min_gain;
  std::vector<std::size_t> order;
  for (std::size_t c = 0; c < e.size(); ++c)
    if (e[c] > 0.0f) order.push_back(c);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return e[a] > e[b] || (e[a] == e[b] && a < b); });
  bool best_repeated = false;
  for (std::size_t rank = 0; rank < order.size(); ++rank) {
    const std::size_t c = order[rank];
    const Eigen::Vector2d p = map.centre(int(c));
    const double gain = reliable_range_weight((p - here).norm(), config_) * double(map.coverage[c]);
    if (gain < floor) continue;
    if (repeats(p)) {
      best_repeated = true;
      continue;
    }
    if (!current.open[std::size_t(tree_of(p - here))]) continue;
    plan.decision = best_repeated ? Decision::kSecondBest : Decision::kBest;
    plan.target = p;
    plan.score = double(e[c]);
    plan.gain = gain;
    plan.node = int(nodes_.size()) - 1;
    plan.tree = tree_of(p - here);
    if (config_.go_back == GoBack::kWhenWorthMore) {
      // Weighed as a kept candidate is (gain_now: the best S within 3 cells, S being computed
      // on every stride-th cell only), so that neither side is favoured.
      bool seen = false;
      const double now = gain_now(map, {p, gain}, here, config_, &seen);
      const double way = travel ? travel(p) : (p - here).norm();
      const Plan back = go_back(map, here, travel, floor);
      if (back.decision == Decision::kGoBack &&
          back.score > worth(seen ? now : gain, config_) * range_cost_weight(way, config_))
        return back;
    }
    return plan;
  }
  return go_back(map, here, travel, floor);
}

double TopologicalMap::gain_floor(const HexMap& map, const std::vector<float>& e,
                                  const Travel& travel) const {
  if (config_.explore_gain <= config_.min_gain) return config_.min_gain;
  const ScanNode& current = nodes_.back();
  for (std::size_t c = 0; c < e.size(); ++c) {
    if (e[c] <= 0.0f) continue;
    const Eigen::Vector2d p = map.centre(int(c));
    const double gain =
        reliable_range_weight((p - current.position).norm(), config_) * double(map.coverage[c]);
    if (gain >= config_.explore_gain && current.open[std::size_t(tree_of(p - current.position))] &&
        !repeats(p))
      return config_.explore_gain;
  }
  // The earlier nodes' kept candidates (the current node's are its map's cells, above).
  for (std::size_t i = 0; i + 1 < nodes_.size(); ++i)
    for (int t = 0; t < 8; ++t) {
      const ScanNode& n = nodes_[i];
      if (!n.open[std::size_t(t)]) continue;
      for (const Candidate& k : n.candidates[std::size_t(t)]) {
        if (repeats(k.position) || (travel && !std::isfinite(travel(k.position)))) continue;
        if (kept_gain(map, k, n.position, config_) >= config_.explore_gain)
          return config_.explore_gain;
      }
    }
  return config_.min_gain;
}

Plan TopologicalMap::go_back(const HexMap& map, const Eigen::Vector2d& here, const Travel& travel,
                             double floor) const {
  // A dead end: back to the nearest open tree — the kept candidate nearest to the robot (by
  // `travel` where given; those no path reaches come last, by the straight line, so that the loop
  // rejects them), of whichever node keeps it; or the one whose gain now per way is largest.
  // While exploring (floor above min_gain) only the candidates worth the floor now.
  Plan plan;
  plan.exploring = floor > config_.min_gain;
  std::pair<bool, double> best{true, 0.0};  // (no path, distance or -gain per way)
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    for (int t = 0; t < 8; ++t) {
      if (!nodes_[i].open[std::size_t(t)]) continue;
      for (const Candidate& k : nodes_[i].candidates[std::size_t(t)]) {
        if (repeats(k.position)) continue;
        const double now = plan.exploring || config_.go_back != GoBack::kNearest
                               ? kept_gain(map, k, nodes_[i].position, config_)
                               : k.gain;
        if (plan.exploring && now < floor) continue;
        const double line = (k.position - here).norm();
        const double d = travel ? travel(k.position) : line;
        const bool no_path = !std::isfinite(d);
        // One no path reaches scores nothing when ranked by worth (going back to it instead of a
        // reachable best would only have it rejected).
        double rank = no_path ? line : d, gain = k.gain;
        double score = config_.go_back == GoBack::kNearest ? k.gain : 0.0;
        if (config_.go_back != GoBack::kNearest && !no_path) {
          gain = now;
          score = worth(gain, config_) * range_cost_weight(d, config_);
          rank = -score;
        }
        const std::pair<bool, double> key{no_path, rank};
        if (plan.decision == Decision::kGoBack && key >= best) continue;
        plan.decision = Decision::kGoBack;
        plan.target = k.position;
        plan.score = score;
        plan.gain = gain;
        plan.node = int(i);
        plan.tree = t;
        best = key;
      }
    }
  return plan;
}

void TopologicalMap::reject(const Eigen::Vector2d& target) {
  rejected_.push_back(target);
  forget_candidates_near(target);
}

int TopologicalMap::open_trees() const {
  int n = 0;
  for (const ScanNode& node : nodes_)
    n += int(std::count(node.open.begin(), node.open.end(), true));
  return n;
}

}  // namespace yawscan::core::reconstruct
