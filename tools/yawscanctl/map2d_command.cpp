// yawscanctl map2d (--carmen LOG | --session DIR) [--virtual-scan farthest|nearest|slice]
// [--odometry-noise MODEL] [--seed N] [--min-travel M] [--min-turn DEG] [--out DIR]
// [--no-overlay] [--json]: the 2D mapping path of paper 001 (daemon/map_builder.hpp) offline, on a
// recorded session (its 3D scans replayed through the daemon's assembler) or on a CARMEN 2D log
// (its corrected poses as the reference, odometry made from them with a documented noise model).
// Writes map.json, map.svg and map.png to --out and prints what it did (docs/cli.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "yawscan/core/map2d/odometry_model.hpp"
#include "yawscan/daemon/map_builder.hpp"
#include "yawscan/daemon/session_replay.hpp"
#include "yawscan/drivers/map2d/carmen_log.hpp"
#include "yawscan/drivers/map2d/line_map_files.hpp"

namespace yawscan::tools {

namespace {

using core::map2d::Pose2;

struct Map2dArgs {
  std::string carmen, session;
  std::string virtual_scan = "farthest";
  std::string noise = "wheels:0.00025,0.5";
  std::uint32_t seed = 1;
  double min_travel_m = 0.5;
  double min_turn_deg = 15.0;
  std::string out;
  std::vector<std::string> set;
  bool overlay = true;
  bool json = false;
};

// MODEL: "none" or "wheels:K[,B]" (K: m^2 of variance per metre of each wheel's travel; B: the
// wheelbase, m; default 0.5).
struct NoiseModel {
  bool enabled = false;
  core::map2d::OdometryNoise noise;
};

core::Expected<NoiseModel> parse_noise(const std::string& text) {
  NoiseModel m;
  if (text == "none") return m;
  const std::string prefix = "wheels:";
  if (text.rfind(prefix, 0) == 0) {
    const std::string rest = text.substr(prefix.size());
    char* end = nullptr;
    const double k = std::strtod(rest.c_str(), &end);
    double b = 0.5;
    bool ok = end != rest.c_str() && std::isfinite(k) && k >= 0.0;
    if (ok && *end == ',') {
      const char* s = end + 1;
      b = std::strtod(s, &end);
      ok = end != s && std::isfinite(b) && b > 0.0;
    }
    if (ok && *end == '\0') {
      m.enabled = true;
      m.noise.k_left = m.noise.k_right = k;
      m.noise.wheelbase_m = b;
      return m;
    }
  }
  return core::make_error(core::ErrorCode::kInvalidArgument,
                          "--odometry-noise '" + text +
                              "': expected none or wheels:K[,B] (K m^2 per m, B wheelbase m)");
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct RunStats {
  std::size_t scans = 0, segments = 0;
  double mapping_s = 0.0;  // wall time inside the map builder
  double max_step_ms = 0.0;
  double data_s = 0.0;  // the recording's own duration
  double wall_s = 0.0;
};

// Trajectory error of the path (estimate or odometry) against reference poses by scan index.
struct PathError {
  double rms_m = 0.0, max_m = 0.0, yaw_rms_deg = 0.0, final_m = 0.0;
};

PathError path_error(const core::map2d::LineMap& map, const std::vector<Pose2>& reference,
                     bool odometry) {
  PathError e;
  std::size_t n = 0;
  double sum = 0.0, yaw = 0.0;
  for (const auto& p : map.path) {
    if (p.scan >= reference.size()) continue;
    const Pose2& est = odometry ? p.odometry : p.estimate;
    const Pose2& ref = reference[p.scan];
    const double d = std::hypot(est.x - ref.x, est.y - ref.y);
    const double a = core::map2d::wrap_angle(est.yaw - ref.yaw) * 180.0 / 3.14159265358979;
    sum += d * d;
    yaw += a * a;
    e.max_m = std::max(e.max_m, d);
    e.final_m = d;
    ++n;
  }
  if (n > 0) {
    e.rms_m = std::sqrt(sum / static_cast<double>(n));
    e.yaw_rms_deg = std::sqrt(yaw / static_cast<double>(n));
  }
  return e;
}

std::optional<double> final_nees(const core::map2d::LineMap& map,
                                 const std::vector<Pose2>& reference) {
  if (map.path.empty() || map.path.back().scan >= reference.size()) return std::nullopt;
  const auto& last = map.path.back();
  const Pose2 d = last.estimate.inverse() * reference[last.scan];
  const Eigen::Vector3d e(d.x, d.y, d.yaw);
  Eigen::LLT<Eigen::Matrix3d> llt(last.cov);
  if (llt.info() != Eigen::Success) return std::nullopt;
  return e.dot(llt.solve(e));
}

int run_carmen(const Map2dArgs& a, NoiseModel model, nlohmann::json& report,
               daemon::MapBuilder*& out_builder, std::optional<daemon::MapBuilder>& storage) {
  const auto t0 = std::chrono::steady_clock::now();
  auto log = drivers::map2d::read_carmen_log(a.carmen);
  if (!log) {
    std::fprintf(stderr, "yawscanctl map2d: %s\n", log.error().message.c_str());
    return kFailure;
  }
  if (log->lasers.empty()) {
    std::fprintf(stderr, "yawscanctl map2d: %s has no laser records\n", a.carmen.c_str());
    return kFailure;
  }
  daemon::MapBuilderOptions options;
  options.lines.circular = false;  // a 180 deg fan
  if (model.enabled) options.slam.odometry = model.noise;
  options.keep_scans = a.overlay;
  storage.emplace(options);
  daemon::MapBuilder& builder = *storage;
  out_builder = &builder;
  const double parse_s = seconds_since(t0);

  // Odometry: the reference increments read back as wheel travel, each wheel's travel disturbed
  // by N(0, K |s|) (fixed seed), and driven again along the arc. The lateral part of a corrected
  // increment (which no wheel odometry measures) is lost on the way: that is odometry error too.
  std::mt19937_64 rng(a.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<Pose2> reference;
  std::vector<Pose2> pending;
  reference.reserve(log->lasers.size());
  Pose2 odom = log->lasers.front().laser_pose;
  Pose2 last_ref = odom, at_last_scan = odom;
  RunStats stats;
  const auto m0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < log->lasers.size(); ++i) {
    const auto& laser = log->lasers[i];
    reference.push_back(laser.laser_pose);
    if (i > 0) {
      const Pose2 inc = last_ref.inverse() * laser.laser_pose;
      const auto w = core::map2d::wheel_travel(inc, model.noise);
      double l = w.left_m, r = w.right_m;
      if (model.enabled) {
        l += unit(rng) * std::sqrt(model.noise.k_left * std::abs(l));
        r += unit(rng) * std::sqrt(model.noise.k_right * std::abs(r));
      }
      odom =
          odom * (model.enabled ? core::map2d::arc_increment(l, r, model.noise.wheelbase_m) : inc);
      last_ref = laser.laser_pose;
    }
    const Pose2 since = at_last_scan.inverse() * odom;
    const bool first = i == 0;
    if (!first && std::hypot(since.x, since.y) < a.min_travel_m &&
        std::abs(since.yaw) < a.min_turn_deg * 3.14159265358979 / 180.0) {
      pending.push_back(odom);
      continue;
    }
    core::map2d::Scan2 scan = drivers::map2d::to_scan2(laser, {}, i);
    scan.odometry = odom;
    const daemon::MapStep step = builder.add_scan(scan, pending);
    pending.clear();
    at_last_scan = odom;
    ++stats.scans;
    stats.segments += step.segments;
  }
  stats.mapping_s = seconds_since(m0);
  stats.data_s = log->lasers.back().time_s - log->lasers.front().time_s;
  stats.wall_s = seconds_since(t0);
  stats.max_step_ms = builder.max_step_ms();
  const auto& map = builder.map();
  const PathError slam = path_error(map, reference, false);
  const PathError odo = path_error(map, reference, true);
  const auto nees = final_nees(map, reference);
  report = {{"input", a.carmen},
            {"records", log->lasers.size()},
            {"skipped_lines", log->skipped_lines},
            {"odometry_noise", a.noise},
            {"seed", a.seed},
            {"scans", stats.scans},
            {"segments", stats.segments},
            {"log_s", stats.data_s},
            {"parse_s", parse_s},
            {"mapping_s", stats.mapping_s},
            {"wall_s", stats.wall_s},
            {"real_time_factor", stats.wall_s > 0 ? stats.data_s / stats.wall_s : 0.0},
            {"mean_step_ms",
             stats.scans > 0 ? 1000.0 * stats.mapping_s / static_cast<double>(stats.scans) : 0.0},
            {"max_step_ms", stats.max_step_ms},
            {"slam_rms_m", slam.rms_m},
            {"slam_max_m", slam.max_m},
            {"slam_final_m", slam.final_m},
            {"slam_yaw_rms_deg", slam.yaw_rms_deg},
            {"odometry_rms_m", odo.rms_m},
            {"odometry_max_m", odo.max_m},
            {"odometry_final_m", odo.final_m},
            {"odometry_yaw_rms_deg", odo.yaw_rms_deg},
            {"final_nees", nees ? nlohmann::json(*nees) : nlohmann::json(nullptr)},
            {"nees_bound_95", 7.8147}};
  return kOk;
}

int run_session(const Map2dArgs& a, nlohmann::json& report, daemon::MapBuilder*& out_builder,
                std::optional<daemon::MapBuilder>& storage) {
  const auto t0 = std::chrono::steady_clock::now();
  auto preset = core::map2d::virtual_scan_preset(a.virtual_scan);
  if (!preset) {
    std::fprintf(stderr, "yawscanctl map2d: %s\n", preset.error().message.c_str());
    return kUsage;
  }
  RunStats stats;
  daemon::ReplayOptions o;
  o.write_clouds = false;
  o.assignments = a.set;
  o.on_config = [&](const config::YawscanConfig& c) {
    config::YawscanConfig adjusted = c;
    for (const auto& [name, value] : config::kVirtualScanNames) {
      if (name == a.virtual_scan) adjusted.map2d.virtual_scan = value;
    }
    daemon::MapBuilderOptions options = daemon::map_builder_options(adjusted);
    options.keep_scans = a.overlay;
    storage.emplace(options);
    out_builder = &*storage;
  };
  o.on_cloud = [&](const core::Cloud& cloud) {
    if (!storage) return;
    const auto m0 = std::chrono::steady_clock::now();
    const daemon::MapStep step = storage->add_cloud(cloud);
    stats.mapping_s += seconds_since(m0);
    ++stats.scans;
    stats.segments += step.segments;
  };
  auto r = daemon::replay_session(a.session, o);
  if (!r) {
    std::fprintf(stderr, "yawscanctl map2d: %s\n", r.error().message.c_str());
    return kFailure;
  }
  if (!storage) {
    std::fprintf(stderr, "yawscanctl map2d: %s: no configuration\n", a.session.c_str());
    return kFailure;
  }
  stats.wall_s = seconds_since(t0);
  report = {{"input", a.session},
            {"virtual_scan", a.virtual_scan},
            {"scans", stats.scans},
            {"segments", stats.segments},
            {"session_s", r->session_s},
            {"mapping_s", stats.mapping_s},
            {"wall_s", stats.wall_s},
            {"real_time_factor", stats.wall_s > 0 ? r->session_s / stats.wall_s : 0.0},
            {"mean_step_ms",
             stats.scans > 0 ? 1000.0 * stats.mapping_s / static_cast<double>(stats.scans) : 0.0},
            {"max_step_ms", storage->max_step_ms()}};
  return kOk;
}

int run_map2d(const Map2dArgs& a) {
  if (a.carmen.empty() == a.session.empty()) {
    std::fprintf(stderr, "yawscanctl map2d: give exactly one of --carmen LOG and --session DIR\n");
    return kUsage;
  }
  auto model = parse_noise(a.noise);
  if (!model) {
    std::fprintf(stderr, "yawscanctl map2d: %s\n", model.error().message.c_str());
    return kUsage;
  }
  nlohmann::json report;
  daemon::MapBuilder* builder = nullptr;
  std::optional<daemon::MapBuilder> storage;
  const int rc = a.carmen.empty() ? run_session(a, report, builder, storage)
                                  : run_carmen(a, *model, report, builder, storage);
  if (rc != kOk) return rc;
  const core::map2d::LineMap map = builder->published();
  report["features"] = map.features.size();
  report["tentative"] = builder->tentative();
  report["objects"] = builder->objects();
  report["observations"] = map.observations;
  report["matched"] = map.matched;
  report["added"] = map.added;
  report["rejected"] = map.rejected;
  report["replaced"] = map.replaced;
  if (!a.out.empty()) {
    drivers::map2d::LineMapMeta meta;
    meta.source = a.carmen.empty() ? a.session : a.carmen;
    meta.virtual_scan = a.carmen.empty() ? a.virtual_scan : "carmen";
    meta.scans = builder->scans_added();
    if (map.path.size() > 1) {
      meta.duration_s = core::to_seconds(map.path.back().time - map.path.front().time);
    }
    auto files = drivers::map2d::write_line_map_files(a.out, map, builder->scans(), meta, {});
    if (!files) {
      std::fprintf(stderr, "yawscanctl map2d: %s\n", files.error().message.c_str());
      return kFailure;
    }
    report["files"] = *files;
  }
  if (a.json) {
    std::printf("%s\n", report.dump(2).c_str());
    return kOk;
  }
  for (const auto& [key, value] : report.items()) {
    if (value.is_array()) {
      for (const auto& v : value) std::printf("file: %s\n", v.get<std::string>().c_str());
    } else if (value.is_string()) {
      std::printf("%s: %s\n", key.c_str(), value.get<std::string>().c_str());
    } else {
      std::printf("%s: %s\n", key.c_str(), value.dump().c_str());
    }
  }
  return kOk;
}

}  // namespace

void add_map2d_command(CLI::App& app, Action& action) {
  static Map2dArgs args;
  CLI::App* c = app.add_subcommand(
      "map2d", "2D line map (virtual 2D scans + line-feature EKF SLAM) of a session or CARMEN log");
  c->add_option("--carmen", args.carmen, "a CARMEN log (FLASER lines; plain or .gz)");
  c->add_option("--session", args.session, "a recorded session (directory or .yss)");
  c->add_option("--virtual-scan", args.virtual_scan,
                "sessions: farthest (paper 001), nearest, slice (a 2D scanner at 0.5 m)")
      ->check(CLI::IsMember({"farthest", "nearest", "slice"}))
      ->capture_default_str();
  c->add_option("--odometry-noise", args.noise,
                "CARMEN: none, or wheels:K[,B] (each wheel's travel ~ N(0, K|s|), wheelbase B m)")
      ->capture_default_str();
  c->add_option("--seed", args.seed, "CARMEN: the odometry noise's seed")->capture_default_str();
  c->add_option("--min-travel", args.min_travel_m,
                "CARMEN: integrate a scan after this much travel (m) ...")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  c->add_option("--min-turn", args.min_turn_deg, "... or this much turn (deg)")
      ->check(CLI::Range(0.0, 360.0))
      ->capture_default_str();
  c->add_option("--set", args.set,
                "sessions: key.path=value changes to the recording's configuration, e.g. "
                "map2d.max_z_m=2.0 (repeatable)");
  c->add_option("--out", args.out, "write map.json, map.svg and map.png here");
  c->add_flag("!--no-overlay", args.overlay, "do not draw the scans in map.svg / map.png");
  c->add_flag("--json", args.json, "one JSON object instead of key: value lines");
  c->callback([&action] { action = [] { return run_map2d(args); }; });
}

}  // namespace yawscan::tools
