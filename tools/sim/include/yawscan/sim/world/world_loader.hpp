// Loading world files (YAML, format in docs/worlds.md) into a World, with every problem reported
// as `FILE:LINE:COL: key.path: reason`, and finding a shipped world by its name.
#pragma once

#include <string>
#include <vector>

#include "yawscan/core/error.hpp"
#include "yawscan/sim/world/world.hpp"

namespace yawscan::sim::world {

// Parses and validates a world's YAML text. On refusal the error (kParse for YAML syntax,
// kInvalidArgument otherwise) lists every problem, one per line, in file order.
core::Expected<World> load_world_text(const std::string& yaml, const std::string& name_for_errors);

// Reads and loads a world file (kNotFound / kPermission / kIo when it cannot be read).
core::Expected<World> load_world(const std::string& path);

// Where shipped worlds are looked for, in order: $YAWSCAN_WORLDS (if set), the source tree's
// config/worlds, PREFIX/share/yawscan/worlds (where `cmake --install` puts them), and
// /usr/share/yawscan/worlds.
std::vector<std::string> world_search_dirs();

// `name_or_path` itself if it is a file; else DIR/NAME.yaml (or DIR/NAME if it already ends in
// .yaml) from the first search dir that has it; else `name_or_path` unchanged.
std::string find_world(const std::string& name_or_path);

// find_world + load_world; when nothing is found, the error lists the places looked in and the
// worlds available there.
core::Expected<World> load_named_world(const std::string& name_or_path);

// The names (file stems) of the worlds in the search dirs, sorted, without duplicates.
std::vector<std::string> available_worlds();

}  // namespace yawscan::sim::world
