// Ground-truth exports of a World for OUT/ground_truth/ (formats in docs/worlds.md, "Ground
// truth"): walls.json (the walls as 2D segments, openings as gaps) and people.csv (their paths).
#pragma once

#include <string>

#include "yawscan/core/error.hpp"
#include "yawscan/sim/world/world.hpp"

namespace yawscan::sim::world {

// walls.json: every wall with its base, height, thickness, material, the solid 2D segments left
// after cutting out its openings, and each opening as a gap. Coordinates rounded to 1 µm.
std::string walls_json(const World& world);

// people.csv: `t_s,person,x_m,y_m`, one row per person at t = k / rate_hz for
// k = 0 .. floor(duration_s * rate_hz). Only the header when there is nothing to sample.
std::string people_csv(const World& world, double duration_s, double rate_hz);

// Writes DIR/NAME atomically (drivers::write_file_atomic), creating DIR if it is missing.
core::Expected<void> write_ground_truth_file(const std::string& dir, const std::string& name,
                                             const std::string& text);

}  // namespace yawscan::sim::world
