// yawscanctl eval cloud: scores 3D clouds against the simulator's ground truth (tools/eval): the
// distance of their points to the true surfaces as made, uncompensated and rotation-only.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "yawscan/drivers/cloud_files.hpp"
#include "yawscan/eval/cloud_eval.hpp"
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
  explicit Report(bool json) : json_(json) {}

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
      std::printf("%s: %s\n", key.c_str(), value ? "yes" : "no");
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

}  // namespace

void add_eval_commands(CLI::App& app, Action& action) {
  static EvalCloudOptions opts;
  CLI::App* ev = app.add_subcommand("eval", "score results against the simulator's ground truth");
  ev->require_subcommand(1);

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
}

}  // namespace yawscan::tools
