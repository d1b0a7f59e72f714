// walls.json and people.csv from a World, and their atomic writing (see ground_truth_files.hpp).
#include "yawscan/sim/world/ground_truth_files.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "yawscan/drivers/file_io.hpp"

namespace yawscan::sim::world {

namespace {

using Json = nlohmann::ordered_json;

double round_um(double v) {
  const double r = std::round(v * 1e6) / 1e6;
  return r == 0.0 ? 0.0 : r;  // no "-0.0"
}

Json xy(const Eigen::Vector2d& p) { return Json::array({round_um(p.x()), round_um(p.y())}); }

Json segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return Json{{"from", xy(a)}, {"to", xy(b)}};
}

}  // namespace

std::string walls_json(const World& world) {
  Json walls = Json::array();
  for (std::size_t i = 0; i < world.walls.size(); ++i) {
    const Wall& w = world.walls[i];
    std::vector<Opening> openings = w.openings;
    std::sort(openings.begin(), openings.end(),
              [](const Opening& a, const Opening& b) { return a.along_m < b.along_m; });
    Json segments = Json::array();
    Json gaps = Json::array();
    double start = 0.0;  // along-distance of the current piece's first point
    for (std::size_t k = 0; k + 1 < w.polyline.size(); ++k) {
      const Eigen::Vector2d a = w.polyline[k];
      const Eigen::Vector2d b = w.polyline[k + 1];
      const double length = (b - a).norm();
      const double end = start + length;
      auto at = [&](double along) -> Eigen::Vector2d {
        return length > 0.0 ? Eigen::Vector2d(a + (b - a) * ((along - start) / length)) : a;
      };
      double solid_from = start;
      for (const Opening& o : openings) {
        const double lo = std::max(o.along_m, start);
        const double hi = std::min(o.along_m + o.width_m, end);
        if (hi <= lo) continue;
        if (lo - solid_from > 1e-9) segments.push_back(segment(at(solid_from), at(lo)));
        gaps.push_back(Json{{"kind", o.sill_m > 0.0 ? "window" : "door"},
                            {"along_m", round_um(o.along_m)},
                            {"width_m", round_um(o.width_m)},
                            {"sill_m", round_um(o.sill_m)},
                            {"head_m", round_um(o.head_m)},
                            {"from", xy(at(lo))},
                            {"to", xy(at(hi))}});
        solid_from = std::max(solid_from, hi);
      }
      if (end - solid_from > 1e-9) segments.push_back(segment(at(solid_from), b));
      start = end;
    }
    Json polyline = Json::array();
    for (const auto& p : w.polyline) polyline.push_back(xy(p));
    const std::size_t m = static_cast<std::size_t>(std::max(w.material, 0));
    walls.push_back(
        Json{{"id", i},
             {"material", m < world.materials.size() ? world.materials[m].name : "default"},
             {"base_z_m", round_um(w.base_z_m)},
             {"height_m", round_um(w.height_m)},
             {"thickness_m", round_um(w.thickness_m)},
             {"polyline", polyline},
             {"segments", segments},
             {"openings", gaps}});
  }
  const Json doc{{"format", "yawscan-walls"},
                 {"version", 1},
                 {"world", world.name},
                 {"units", "m"},
                 {"walls", walls}};
  // Names come from the file and need not be UTF-8; bad bytes become U+FFFD, never a throw.
  return doc.dump(1, ' ', false, Json::error_handler_t::replace) + "\n";
}

std::string people_csv(const World& world, double duration_s, double rate_hz) {
  std::string out = "t_s,person,x_m,y_m\n";
  if (!(rate_hz > 0.0) || !(duration_s >= 0.0) || !std::isfinite(duration_s * rate_hz)) {
    return out;
  }
  const long long samples = static_cast<long long>(std::floor(duration_s * rate_hz + 1e-9));
  char line[96];
  for (long long k = 0; k <= samples; ++k) {
    const double t = static_cast<double>(k) / rate_hz;
    for (std::size_t i = 0; i < world.people.size(); ++i) {
      const Eigen::Vector2d p = world.person_at(i, t);
      const int n = std::snprintf(line, sizeof line, "%.6f,%zu,%.4f,%.4f\n", t, i, p.x(), p.y());
      if (n > 0) out.append(line, std::min(static_cast<std::size_t>(n), sizeof line - 1));
    }
  }
  return out;
}

core::Expected<void> write_ground_truth_file(const std::string& dir, const std::string& name,
                                             const std::string& text) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    return core::make_error(core::ErrorCode::kIo,
                            "cannot create the ground-truth folder " + dir + ": " + ec.message());
  }
  return drivers::write_file_atomic(dir + "/" + name, text);
}

}  // namespace yawscan::sim::world
