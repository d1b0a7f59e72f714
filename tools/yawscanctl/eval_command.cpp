// yawscanctl eval cloud | map2d (| reconstruct: eval_reconstruct_command.cpp): scores results
// against the simulator's ground truth (tools/eval): 3D clouds by the distance of their points to
// the true surfaces (as made, uncompensated and rotation-only), 2D line maps by coverage of the
// true walls, spurious length, endpoint and path errors and the NEES of the final pose.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "commands.hpp"
#include "yawscan/drivers/cloud_files.hpp"
#include "yawscan/drivers/file_io.hpp"
#include "yawscan/drivers/map2d/line_map_files.hpp"
#include "yawscan/eval/cloud_eval.hpp"
#include "yawscan/eval/map2d_eval.hpp"
#include "yawscan/eval/truth_files.hpp"

namespace yawscan::tools {

namespace {

struct EvalCloudOptions {
  std::string truth;
  std::vector<std::string> clouds;
  bool json = false;
  bool no_anchor = false;
};

// The one place that reads a cloud file (.ply, .pcd, .3d + .pose: drivers/cloud_files.hpp).
core::Expected<core::Cloud> load_cloud(const std::string& path) {
  return drivers::read_cloud(path);
}

// One block of `key: value` lines (text) or one object (JSON) per cloud and for the total.
class Report {
 public:
  // Booleans print as yes / no (or true / false with `true_false`); JSON has them as booleans.
  explicit Report(bool json, bool true_false = false) : json_(json), true_false_(true_false) {}

  void add(const std::string& key, const std::string& value) {
    if (json_) {
      object_[key] = value;
    } else {
      std::printf("%s: %s\n", key.c_str(), value.c_str());
    }
  }
  void add(const std::string& key, std::size_t value) {
    if (json_) {
      object_[key] = value;
    } else {
      std::printf("%s: %zu\n", key.c_str(), value);
    }
  }
  void add(const std::string& key, bool value) {
    if (json_) {
      object_[key] = value;
    } else {
      std::printf("%s: %s\n", key.c_str(),
                  true_false_ ? (value ? "true" : "false") : (value ? "yes" : "no"));
    }
  }
  void add_number(const std::string& key, std::optional<double> value) {  // nullopt: n/a
    if (json_) {
      object_[key] = value ? nlohmann::ordered_json(*value) : nlohmann::ordered_json(nullptr);
    } else if (value) {
      std::printf("%s: %.4f\n", key.c_str(), *value);
    } else {
      std::printf("%s: n/a\n", key.c_str());
    }
  }
  nlohmann::ordered_json take() { return std::exchange(object_, nlohmann::ordered_json::object()); }

 private:
  bool json_;
  bool true_false_;
  nlohmann::ordered_json object_ = nlohmann::ordered_json::object();
};

void report_eval(Report& r, const eval::CloudEval& e, bool per_cloud) {
  r.add("points", e.points);
  r.add("evaluated", e.evaluated);
  r.add("excluded_people", e.excluded_people);
  r.add("ignored_short_range", e.ignored_short_range);
  r.add("people_by", std::string(eval::people_by_name(e.people_by)));
  r.add("anchored", e.anchored);
  if (per_cloud) {
    const auto anchored = [&](double x) {
      return e.anchored ? std::optional<double>(x) : std::nullopt;
    };
    r.add_number("start_offset_m", anchored(e.start_offset_m));
    r.add_number("start_turn_deg", anchored(e.start_turn_rad * 180.0 / std::numbers::pi));
  }
  for (eval::Variant v : eval::kVariants) {
    const std::string name = eval::variant_name(v);
    const eval::VariantEval& ve = e[v];
    const bool ok = ve.available && ve.stats.count > 0;
    const auto num = [&](double x) { return ok ? std::optional<double>(x) : std::nullopt; };
    r.add_number(name + "_rms_m", num(ve.stats.rms_m));
    r.add_number(name + "_mean_m", num(ve.stats.mean_m));
    r.add_number(name + "_median_m", num(ve.stats.median_m));
    r.add_number(name + "_p95_m", num(ve.stats.p95_m));
    r.add_number(name + "_max_m", num(ve.stats.max_m));
    r.add_number(name + "_within_5cm", num(ve.stats.within_fraction));
    if (!ve.available) r.add(name + "_unavailable", ve.unavailable_reason);
  }
}

int run_eval_cloud(const EvalCloudOptions& o) {
  auto truth = eval::load_ground_truth(o.truth);
  if (!truth) {
    std::fprintf(stderr, "yawscanctl eval cloud: %s\n", truth.error().message.c_str());
    return kFailure;
  }
  eval::CloudEvalConfig config;
  config.anchor = !o.no_anchor;
  const eval::CloudEvaluator evaluator(std::move(*truth), config);

  Report r(o.json);
  nlohmann::ordered_json clouds = nlohmann::ordered_json::array();
  std::vector<eval::CloudEval> done;
  bool failed = false;
  for (const std::string& path : o.clouds) {
    auto e = load_cloud(path).and_then([&](const core::Cloud& c) { return evaluator.evaluate(c); });
    if (!e) {
      const std::string& why = e.error().message;
      std::fprintf(stderr, "yawscanctl eval cloud: %s%s\n",
                   why.rfind(path, 0) == 0 ? "" : (path + ": ").c_str(), why.c_str());
      failed = true;
      continue;
    }
    if (!done.empty() && !o.json) std::printf("\n");
    r.add("cloud", path);
    report_eval(r, *e, true);
    if (o.json) clouds.push_back(r.take());
    done.push_back(std::move(*e));
  }
  if (o.json) {
    nlohmann::ordered_json total = nullptr;
    if (!done.empty()) {
      r.add("clouds", done.size());
      report_eval(r, eval::combine(done, config), false);
      total = r.take();
    }
    std::printf("%s\n",
                nlohmann::ordered_json{{"clouds", clouds}, {"total", total}}.dump(1).c_str());
  } else if (!done.empty()) {
    std::printf("\ntotal: %zu %s\n", done.size(), done.size() == 1 ? "cloud" : "clouds");
    report_eval(r, eval::combine(done, config), false);
  }
  return failed ? kFailure : kOk;
}

struct EvalMap2dOptions {
  std::string truth;
  std::string map;
  bool json = false;
  bool no_anchor = false;
  bool no_occlusion = false;
  eval::Map2dEvalConfig config;
  double height_m = std::numeric_limits<double>::quiet_NaN();  // NaN: not given
  std::string svg;                                             // empty: no picture
};

core::Expected<core::map2d::LineMap> load_line_map(const std::string& path) {
  auto text = drivers::read_file(path);
  if (!text) return tl::unexpected(text.error());
  auto file = drivers::map2d::parse_line_map_json(*text, path);
  if (!file) return tl::unexpected(file.error());
  return std::move(file->map);
}

int run_eval_map2d(const EvalMap2dOptions& o) {
  const auto fail = [](const std::string& why) {
    std::fprintf(stderr, "yawscanctl eval map2d: %s\n", why.c_str());
    return kFailure;
  };
  auto truth = eval::load_map2d_truth(o.truth, !o.no_occlusion);
  if (!truth) return fail(truth.error().message);
  auto map = load_line_map(o.map);
  if (!map) return fail(map.error().message);

  eval::Map2dEvalConfig config = o.config;
  config.anchor = !o.no_anchor;
  config.occlusion = !o.no_occlusion;
  if (std::isfinite(o.height_m)) {  // a horizontal scan sees at that one height
    config.scan_height_m = o.height_m;
    config.band_min_z_m = config.band_max_z_m = o.height_m;
    config.band_heights = 1;
  }
  if (!(config.band_max_z_m >= config.band_min_z_m)) {  // NaN too
    return fail("--band-max-z must be a number at least --band-min-z");
  }
  const eval::Map2dEvaluator evaluator(std::move(*truth), config);
  auto e = evaluator.evaluate(*map);
  if (!e) return fail(o.map + ": " + e.error().message);
  if (!o.svg.empty()) {
    if (auto ok = drivers::write_file_atomic(o.svg, eval::map2d_eval_svg(evaluator, *e)); !ok) {
      return fail(ok.error().message);
    }
  }

  Report r(o.json, /*true_false=*/true);
  r.add("map", o.map);
  for (const eval::Map2dReportItem& item : eval::map2d_report(*e)) {
    std::visit(
        [&](const auto& v) {
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::optional<double>>) {
            r.add_number(item.key, v);
          } else {
            r.add(item.key, v);
          }
        },
        item.value);
  }
  if (o.json) std::printf("%s\n", r.take().dump(1).c_str());
  return kOk;
}

}  // namespace

void add_eval_commands(CLI::App& app, Action& action) {
  static EvalCloudOptions opts;
  CLI::App* ev = app.add_subcommand("eval", "score results against the simulator's ground truth");
  ev->require_subcommand(1);
  add_eval_reconstruct_command(*ev, action);

  CLI::App* c = ev->add_subcommand(
      "cloud",
      "distances of clouds' points to the true surfaces: as made, uncompensated, "
      "rotation-only");
  c->add_option("--truth", opts.truth, "the simulator's OUT/ground_truth folder")->required();
  c->add_flag("--json", opts.json, "one JSON object: {\"clouds\": [...], \"total\": {...}}");
  c->add_flag("--no-anchor", opts.no_anchor,
              "compare in the cloud's odometry frame as stored (default: start each scan at the "
              "true pose)");
  c->add_option("CLOUD", opts.clouds, "cloud files (formats as drivers/cloud_files.hpp reads)")
      ->required();
  c->callback([&action] { action = [] { return run_eval_cloud(opts); }; });

  static EvalMap2dOptions map_opts;
  CLI::App* m = ev->add_subcommand(
      "map2d",
      "a 2D line map against the true walls: coverage, spurious length, endpoint and path "
      "errors, NEES");
  m->add_option("--truth", map_opts.truth,
                "the simulator's OUT/ground_truth folder (walls.json, trajectory.csv)")
      ->required();
  m->add_flag("--json", map_opts.json, "one JSON object with the same keys");
  m->add_flag("--no-anchor", map_opts.no_anchor,
              "score the map and path as stored (default: move them so that the first path pose "
              "is the true one)");
  m->add_option("--max-range", map_opts.config.max_range_m,
                "metres: wall farther than this from every true pose is not observable")
      ->default_val(map_opts.config.max_range_m)
      ->check(CLI::Range(0.01, 1000.0));
  m->add_option("--tolerance-m", map_opts.config.tolerance_m,
                "coverage: a wall sample this close (perpendicular) to a map segment is covered")
      ->default_val(map_opts.config.tolerance_m)
      ->check(CLI::Range(0.0, 10.0));
  m->add_option("--tolerance-deg", map_opts.config.tolerance_deg,
                "coverage: ... if the segment is at most this many degrees off the wall")
      ->default_val(map_opts.config.tolerance_deg)
      ->check(CLI::Range(0.0, 90.0));
  m->add_option("--height-m", map_opts.height_m,
                "the walls as cut at this height (a horizontal scan's): openings are gaps only "
                "where open at it, walls not reaching it are left out (default: every wall, "
                "every opening a gap); the band for occlusion is then this one height above the "
                "base (over --band-min-z and --band-max-z)");
  m->add_option("--band-min-z", map_opts.config.band_min_z_m,
                "observability in 3D: the virtual scan's band starts this high above the base "
                "(map2d.min_z_m)")
      ->default_val(map_opts.config.band_min_z_m)
      ->check(CLI::Range(-10.0, 100.0));
  m->add_option("--band-max-z", map_opts.config.band_max_z_m,
                "... and ends this high (map2d.max_z_m)")
      ->default_val(map_opts.config.band_max_z_m)
      ->check(CLI::Range(-10.0, 100.0));
  m->add_flag("--no-occlusion", map_opts.no_occlusion,
              "observability in plan against the walls only (default with world_mesh.ply: a "
              "wall hidden at every height of the band by what stands before it is not "
              "observable)");
  m->add_option("--svg", map_opts.svg,
                "also draw the scoring here: observable wall covered (green) and not (red), map "
                "segments (blue) with their spurious parts (orange), the true path");
  m->add_option("MAP", map_opts.map, "the line map JSON (yawscanctl map2d's map.json)")->required();
  m->callback([&action] { action = [] { return run_eval_map2d(map_opts); }; });
}

}  // namespace yawscan::tools
