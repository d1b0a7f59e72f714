// The 2D line map on disk: JSON ("yawscan-line-map" version 1, what tools/eval reads back), an
// SVG drawing and a PNG picture (libpng) of the map, the robot's path and optional scan overlays.
// The codecs are pure (bytes in and out); write_line_map_files writes all three atomically.
// docs/formats.md describes the JSON and the drawing.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "yawscan/core/error.hpp"
#include "yawscan/core/map2d/types.hpp"

namespace yawscan::drivers::map2d {

inline constexpr std::string_view kLineMapFormat = "yawscan-line-map";
inline constexpr int kLineMapVersion = 1;

// The largest JSON text parse_line_map_json takes.
inline constexpr std::size_t kMaxLineMapJsonBytes = std::size_t{256} << 20;

// What a map was made from, carried in the JSON's "meta" object.
struct LineMapMeta {
  std::string source;        // the input: a session directory, a CARMEN log, ...
  std::string virtual_scan;  // "farthest", "nearest", "slice" or "carmen"
  double duration_s = 0.0;   // the run's span of scan times
  std::uint64_t scans = 0;   // scans fed to the SLAM
  std::vector<std::pair<std::string, std::string>> notes;  // free key/value text, in order
};

// A parsed JSON file.
struct LineMapFile {
  core::map2d::LineMap map;
  LineMapMeta meta;
};

// The JSON text: one feature and one path pose per line. Numbers are printed shortest
// round-trip (parse_line_map_json reads back the very same doubles); NaN and infinities are
// written as null (and read back as NaN).
std::string line_map_json(const core::map2d::LineMap& map, const LineMapMeta& meta);

// Reads line_map_json's text. kParse "NAME: key: reason" (e.g. "map.json: features[3].frame.yaw:
// missing") for a missing or mistyped field, another format or version, or counts.features /
// counts.path that disagree with the arrays. Never throws; text over kMaxLineMapJsonBytes is
// refused. The derived fields (from, to, length) are not read.
core::Expected<LineMapFile> parse_line_map_json(std::string_view text,
                                                const std::string& name_for_errors);

// The drawing: world metres to pixels at px_per_m (lowered so that neither side exceeds max_px),
// y up, bounds fitted to everything drawn plus margin_m. Map segments black, the SLAM's path blue,
// the odometry path grey (dashed), start (green circle) and end (red square) markers, overlay scan
// points light red, a scale bar (1, 5, 10, 50, 100, 500 ... m: the longest up to a quarter of the
// width) at the bottom left.
struct RenderOptions {
  double px_per_m = 50.0;
  int max_px = 4000;  // clamped to [16, 16384]
  double margin_m = 1.0;
  double line_width_px = 2.0;
  bool show_scans = true;  // the overlay scans
  bool show_path = true;   // the SLAM's estimate, with the markers
  bool show_odometry = true;
  std::size_t svg_max_points = 100000;  // the SVG draws every k-th overlay point to stay under it
};

// The picture's size in pixels for these inputs (what both renderers use).
struct RenderSize {
  int width = 0, height = 0;
  double px_per_m = 0.0;
};
RenderSize line_map_render_size(const core::map2d::LineMap& map,
                                std::span<const core::map2d::Scan2> overlay,
                                const RenderOptions& options);

// SVG 1.1 text: each feature is one <line> (nothing else is a <line>), the paths <polyline>s, the
// overlay points <circle>s (about 40 bytes each; at most svg_max_points of them). Each overlay
// Scan2's points are moved into the world by the path pose whose `scan` equals the Scan2's index
// (scans without one are not drawn).
std::string line_map_svg(const core::map2d::LineMap& map,
                         std::span<const core::map2d::Scan2> overlay, const RenderOptions& options);

// The same drawing rasterised (RGB, 8 bits, white background) and PNG-encoded. Empty when libpng
// fails (it does not for valid sizes).
std::vector<std::uint8_t> line_map_png(const core::map2d::LineMap& map,
                                       std::span<const core::map2d::Scan2> overlay,
                                       const RenderOptions& options);

// Creates `dir` (and its parents) and writes dir/map.json, dir/map.svg and dir/map.png, each
// atomically. Returns the paths written; errors name the path.
core::Expected<std::vector<std::string>> write_line_map_files(
    const std::string& dir, const core::map2d::LineMap& map,
    std::span<const core::map2d::Scan2> overlay, const LineMapMeta& meta,
    const RenderOptions& options = {});

}  // namespace yawscan::drivers::map2d
