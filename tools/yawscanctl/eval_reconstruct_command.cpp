// yawscanctl eval reconstruct --truth GROUND_TRUTH_DIR RUN_DIR [--json]: scores a reconstruction
// run (yawscan-sim-reconstruct's or the demo's) against the simulator's ground truth
// (tools/eval/reconstruct_eval.hpp): per-scan registration error, visible surface covered within
// 3 cm and from two directions, scans and path length.
#include <nlohmann/json.hpp>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "commands.hpp"
#include "yawscan/drivers/cloud_files.hpp"
#include "yawscan/drivers/file_io.hpp"
#include "yawscan/eval/reconstruct_eval.hpp"
#include "yawscan/eval/truth_files.hpp"

namespace yawscan::tools {

namespace {

struct Options {
  std::string truth, run;
  bool json = false;
  double reach = 0.0;     // > 0: report the scans and path it took to cover this fraction
  std::string uncovered;  // a .ply file for the visible samples not covered
  eval::ReconstructEvalConfig config;
};

int fail(const std::string& what) {
  std::fprintf(stderr, "yawscanctl eval reconstruct: %s\n", what.c_str());
  return kFailure;
}

int score(const Options& o);

// run.json is read with nlohmann::json's typed accessors: a field of the wrong type throws, and
// is reported as the file's fault.
int run_eval_reconstruct(const Options& o) {
  try {
    return score(o);
  } catch (const nlohmann::json::exception& e) {
    return fail(o.run + "/run.json: " + e.what());
  }
}

bool is_ply(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".ply" && !std::filesystem::path(path).stem().empty();
}

int score(const Options& o) {
  namespace fs = std::filesystem;
  if (!o.uncovered.empty() && !is_ply(o.uncovered)) {
    std::fprintf(stderr, "yawscanctl eval reconstruct: --uncovered %s: not a .ply file\n",
                 o.uncovered.c_str());
    return kUsage;
  }
  const std::string mesh_path = (fs::path(o.truth) / "world_mesh.ply").string();
  const std::string poses_path = (fs::path(o.truth) / "scan_poses.csv").string();
  const std::string run_path = (fs::path(o.run) / "run.json").string();
  auto mesh_text = drivers::read_file(mesh_path);
  if (!mesh_text) return fail(mesh_text.error().message);
  auto mesh = eval::parse_world_mesh_ply(*mesh_text, mesh_path);
  if (!mesh) return fail(mesh.error().message);
  auto poses_text = drivers::read_file(poses_path);
  if (!poses_text) return fail(poses_text.error().message);
  auto truth = eval::parse_scan_poses_csv(*poses_text, poses_path);
  if (!truth) return fail(truth.error().message);
  auto run_text = drivers::read_file(run_path);
  if (!run_text) return fail(run_text.error().message);
  const nlohmann::json run = nlohmann::json::parse(*run_text, nullptr, false);
  if (run.is_discarded() || !run.contains("per_scan") || !run["per_scan"].is_array())
    return fail(run_path + ": not a reconstruction run (no per_scan array)");

  std::vector<core::Cloud> model;
  std::vector<Eigen::Isometry3d> registered;
  for (std::size_t i = 0;; ++i) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "scan%03zu.ply", i);
    const fs::path p = fs::path(o.run) / "clouds" / stem;
    if (!fs::exists(p)) break;
    auto cloud = drivers::read_cloud(p.string());
    if (!cloud) return fail(cloud.error().message);
    registered.push_back(cloud->origin.isometry());
    model.push_back(std::move(*cloud));
  }
  if (model.size() != truth->size())
    return fail(std::to_string(model.size()) + " clouds in " + o.run + "/clouds but " +
                std::to_string(truth->size()) + " poses in " + poses_path);
  eval::ReconstructEvalConfig config = o.config;
  config.keep_uncovered = !o.uncovered.empty();
  const eval::ReconstructEval e =
      eval::evaluate_reconstruction(*mesh, *truth, registered, model, config);
  if (!o.uncovered.empty()) {
    core::Cloud holes;
    for (const Eigen::Vector3d& p : e.uncovered) {
      core::CloudPoint q;
      q.world = p.cast<float>();
      holes.push(q);
    }
    const fs::path file(o.uncovered);
    const std::string dir = file.has_parent_path() ? file.parent_path().string() : ".";
    auto written =
        drivers::write_cloud(holes, core::formats::CloudFormat::kPly, dir, file.stem().string());
    if (!written) return fail(written.error().message);
  }
  const double path_m = run.value("path_m", 0.0);
  // The path driven before each scan: as the run recorded it where it did, else the sum of the
  // planned paths (a leg replanned round an obstacle or cut short differs from its plan).
  std::vector<double> path_after;
  double driven = 0.0;
  for (const auto& scan : run["per_scan"]) {
    if (scan.contains("path_before_m")) driven = scan["path_before_m"].get<double>();
    path_after.push_back(driven);
    if (!scan.contains("path")) continue;
    const auto& p = scan["path"];
    for (std::size_t k = 1; k < p.size(); ++k)
      driven += std::hypot(p[k][0].get<double>() - p[k - 1][0].get<double>(),
                           p[k][1].get<double>() - p[k - 1][1].get<double>());
  }
  if (o.json) {
    nlohmann::json per = nlohmann::json::array();
    for (const auto& p : e.poses) {
      nlohmann::json j = {
          {"scan", p.scan}, {"error_m", p.translation_m}, {"yaw_error_deg", p.yaw_deg}};
      if (std::size_t(p.scan) < e.covered_after.size())
        j["covered_after"] = e.covered_after[std::size_t(p.scan)];
      if (std::size_t(p.scan) < path_after.size())
        j["path_before_m"] = path_after[std::size_t(p.scan)];
      per.push_back(std::move(j));
    }
    nlohmann::json kinds = nlohmann::json::object();
    for (std::size_t k = 0; k < e.by_kind.size(); ++k) {
      const eval::SurfaceCoverage& c = e.by_kind[k];
      kinds[eval::to_string(eval::SurfaceKind(k))] = {
          {"visible_area_m2", c.visible_m2},
          {"covered", c.visible_m2 > 0.0 ? c.covered_m2 / c.visible_m2 : 0.0},
          {"two_directions", c.visible_m2 > 0.0 ? c.two_directions_m2 / c.visible_m2 : 0.0}};
    }
    const nlohmann::json j = {{"scans", e.scans},
                              {"path_m", path_m},
                              {"stopped_by_itself", run.value("stopped_by_itself", false)},
                              {"covered", e.covered},
                              {"two_directions", e.two_directions},
                              {"visible_area_m2", e.visible_area_m2},
                              {"surface_area_m2", e.surface_area_m2},
                              {"viewpoints", e.viewpoints},
                              {"by_kind", kinds},
                              {"mean_error_m", e.mean_translation_m},
                              {"max_error_m", e.max_translation_m},
                              {"max_yaw_error_deg", e.max_yaw_deg},
                              {"per_scan", per}};
    std::printf("%s\n", j.dump(1).c_str());
    return kOk;
  }
  std::printf("scans %d, path %.1f m, stopped by itself: %s\n", e.scans, path_m,
              run.value("stopped_by_itself", false) ? "yes" : "no");
  std::printf("visible surface %.1f m2 of %.1f m2 (%zu viewpoints)\n", e.visible_area_m2,
              e.surface_area_m2, e.viewpoints);
  std::printf("covered within %.0f mm: %.1f %%, from two directions: %.1f %%\n",
              o.config.within_m * 1000.0, 100.0 * e.covered, 100.0 * e.two_directions);
  for (std::size_t k = 0; k < e.by_kind.size(); ++k) {
    const eval::SurfaceCoverage& c = e.by_kind[k];
    if (c.visible_m2 <= 0.0) continue;
    std::printf("  %s: %.1f m2 visible, %.1f %% covered, %.1f %% from two directions\n",
                eval::to_string(eval::SurfaceKind(k)), c.visible_m2,
                100.0 * c.covered_m2 / c.visible_m2, 100.0 * c.two_directions_m2 / c.visible_m2);
  }
  if (o.reach > 0.0) {
    std::size_t k = 0;
    while (k < e.covered_after.size() && e.covered_after[k] < o.reach) ++k;
    if (k < e.covered_after.size())
      std::printf("%.1f %% covered after %zu scans and %.1f m\n", 100.0 * o.reach, k + 1,
                  k < path_after.size() ? path_after[k] : path_m);
    else
      std::printf("%.1f %% never covered\n", 100.0 * o.reach);
  }
  std::printf("registration: mean %.3f m, max %.3f m, max yaw %.2f deg\n", e.mean_translation_m,
              e.max_translation_m, e.max_yaw_deg);
  return kOk;
}

}  // namespace

void add_eval_reconstruct_command(CLI::App& eval, Action& action) {
  static Options opts;
  CLI::App* r = eval.add_subcommand(
      "reconstruct",
      "a reconstruction run against the truth: registration per scan, surface coverage");
  r->add_option("--truth", opts.truth, "the run's ground_truth folder")->required();
  r->add_option("RUN_DIR", opts.run, "the run's folder (run.json, clouds/)")->required();
  r->add_flag("--json", opts.json, "one JSON object");
  r->add_option("--within", opts.config.within_m,
                "metres: a sample this close to a point is covered")
      ->capture_default_str();
  r->add_option("--sample-spacing", opts.config.sample_spacing_m,
                "metres between true-surface samples")
      ->capture_default_str();
  r->add_option("--view-spacing", opts.config.view_spacing_m, "metres between viewpoints")
      ->capture_default_str();
  r->add_option("--min-direction", opts.config.min_direction_deg,
                "degrees between two views to count as two directions")
      ->capture_default_str();
  r->add_option("--uncovered", opts.uncovered,
                "write the visible samples no model point covers to this .ply file");
  r->add_option("--min-incidence", opts.config.min_incidence_deg,
                "degrees between a line of sight and the surface it sees, at least (0: edge-on "
                "counts)")
      ->capture_default_str();
  r->add_option("--reach", opts.reach,
                "a fraction (0..1): print the scans and path it took to cover that much")
      ->check(CLI::Range(0.0, 1.0));
  r->callback([&action] { action = [] { return run_eval_reconstruct(opts); }; });
}

}  // namespace yawscan::tools
