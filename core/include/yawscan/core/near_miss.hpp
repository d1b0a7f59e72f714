// "Did you mean …?": the closest of the known names to a misspelt one, at most two edits away
// (Levenshtein). The configuration and the world files suggest keys with it.
#pragma once

#include <string>
#include <vector>

namespace yawscan::core {

std::size_t edit_distance(const std::string& a, const std::string& b);
// The nearest of `known` within two edits, or "" when none is that near.
std::string closest_name(const std::string& name, const std::vector<std::string>& known);

}  // namespace yawscan::core
