// yawscanctl register REFERENCE READING [--guess POSE] [--frame world|local] [--mode
// modified|plain] [--bounds H,V,YAW,TILT] [--sampling-ratio N] [--axis x|y|z]
// [--intensity-epsilon E] [--max-iterations N] [--update svd|plane]
// [--start-gate M] [--min-gate M] [--json]: registers two scan files (PLY, PCD, CSV,
// 3DTK .3d + .pose) with the modified ICP of paper 000 (core/registration/) and prints the rigid
// transform that maps READING into REFERENCE's frame, the reading scan's registered pose and the
// residuals (docs/cli.md, docs/registration.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "yawscan/core/formats/pose_text.hpp"
#include "yawscan/core/registration/scan_pair.hpp"
#include "yawscan/drivers/cloud_files.hpp"

namespace yawscan::tools {
namespace {

using core::registration::PairConfig;
using core::registration::PairFrame;

constexpr double kDeg = std::numbers::pi / 180.0;

struct RegisterArgs {
  std::string reference, reading, guess, bounds;
  std::string frame = "world";
  std::string mode = "modified";
  std::string update = "svd";
  std::string axis = "z";
  double sampling_ratio = 2.0;
  double voxel_m = 0.0, model_voxel_m = 0.0, min_range_m = 0.1, max_range_m = 80.0;
  double intensity_epsilon = 0.15;
  int max_iterations = core::registration::IcpConfig{}.max_iterations;
  double start_gate_m = core::registration::IcpConfig{}.start_gate_m;
  double min_gate_m = core::registration::IcpConfig{}.min_gate_m;
  bool json = false, accelerate = true, project = true;
};

nlohmann::json matrix_rows(const Eigen::Isometry3d& t) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(t.matrix()(r, c));
    rows.push_back(row);
  }
  return rows;
}

// "H,V,YAW,TILT": metres, metres, degrees, degrees.
bool parse_bounds(const std::string& text, core::registration::OdometryBounds& b) {
  double v[4];
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &v[3], &tail) != 4)
    return false;
  for (double x : v)
    if (!std::isfinite(x) || x < 0.0) return false;
  b = {v[0], v[1], v[2] * kDeg, v[3] * kDeg};
  return true;
}

int run_register(const RegisterArgs& a) {
  PairConfig config;
  config.frame = a.frame == "local" ? PairFrame::kLocal : PairFrame::kWorld;
  config.icp.mode = a.mode == "plain" ? core::registration::IcpMode::kPlain
                                      : core::registration::IcpMode::kModified;
  config.icp.max_iterations = a.max_iterations;
  config.icp.intensity_epsilon = a.intensity_epsilon;
  config.icp.accelerate = a.accelerate;
  config.icp.update = a.update == "plane" ? core::registration::IcpUpdate::kPlane
                                          : core::registration::IcpUpdate::kSvd;
  config.icp.start_gate_m = a.start_gate_m;
  config.icp.min_gate_m = a.min_gate_m;
  config.icp.project_to_surface = a.project;
  config.selection.sampling_ratio = a.sampling_ratio;
  config.selection.voxel_m = a.voxel_m;
  config.selection.min_range_m = a.min_range_m;
  config.selection.max_range_m = a.max_range_m;
  config.model_voxel_m = a.model_voxel_m;
  config.turning_axis = a.axis == "x"   ? Eigen::Vector3f::UnitX()
                        : a.axis == "y" ? Eigen::Vector3f::UnitY()
                                        : Eigen::Vector3f::UnitZ();
  std::optional<Eigen::Isometry3d> guess;
  if (!a.guess.empty()) {
    auto g = core::formats::parse_pose_text(a.guess);
    if (!g) {
      std::fprintf(stderr, "yawscanctl register: --guess: %s\n", g.error().message.c_str());
      return kUsage;
    }
    guess = *g;
  }
  // Without any odometry (the local frame from identity) the bounds must span the whole
  // motion between the scans; with a guess or the files' poses, odometry-sized bounds.
  const bool blind = config.frame == PairFrame::kLocal && !guess;
  config.bounds = blind ? core::registration::OdometryBounds{3.0, 0.3, 30 * kDeg, 5 * kDeg}
                        : core::registration::OdometryBounds{0.3, 0.05, 5 * kDeg, 2 * kDeg};
  if (!a.bounds.empty() && !parse_bounds(a.bounds, config.bounds)) {
    std::fprintf(stderr,
                 "yawscanctl register: --bounds '%s': expected H,V,YAW,TILT (m, m, deg, deg; "
                 "all >= 0)\n",
                 a.bounds.c_str());
    return kUsage;
  }
  auto reference = drivers::read_cloud(a.reference);
  if (!reference) {
    std::fprintf(stderr, "yawscanctl register: %s\n", reference.error().message.c_str());
    return kFailure;
  }
  auto reading = drivers::read_cloud(a.reading);
  if (!reading) {
    std::fprintf(stderr, "yawscanctl register: %s\n", reading.error().message.c_str());
    return kFailure;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = core::registration::register_pair(*reference, *reading, config, guess);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  const Eigen::Isometry3d& t = r.icp.transform;
  nlohmann::json report;
  report["transform"] = matrix_rows(t);
  report["pose"] = matrix_rows(r.reading_pose);
  report["pose_text"] = core::formats::format_pose_text(r.reading_pose);
  report["rmse"] = r.icp.rmse_m;
  report["iterations"] = r.icp.iterations;
  report["converged"] = r.icp.converged;
  report["time_ms"] = ms;
  report["frame"] = a.frame;
  report["mode"] = a.mode;
  report["update"] = a.update;
  report["points"] = {{"reference", reference->size()},
                      {"reading", reading->size()},
                      {"selected", r.selection.kept},
                      {"correspondences", r.icp.correspondences}};
  report["rejected"] = {{"intensity", r.icp.rejected_intensity},
                        {"region", r.icp.rejected_region},
                        {"size", r.icp.rejected_size},
                        {"direction", r.icp.rejected_direction},
                        {"side", r.icp.rejected_side}};
  report["intensity_used"] = r.intensity_used;
  if (a.json) {
    std::printf("%s\n", report.dump(2).c_str());
  } else {
    std::printf("transform (reading -> reference, %s frame):\n", a.frame.c_str());
    for (int row = 0; row < 4; ++row)
      std::printf("  % .6f % .6f % .6f % .6f\n", t.matrix()(row, 0), t.matrix()(row, 1),
                  t.matrix()(row, 2), t.matrix()(row, 3));
    std::printf("reading pose: %s (x,y,z m; roll,pitch,yaw deg)\n",
                core::formats::format_pose_text(r.reading_pose).c_str());
    std::printf("rmse: %.4f m over %zu correspondences of %zu selected (%zu points)\n",
                r.icp.rmse_m, r.icp.correspondences, r.selection.kept, reading->size());
    std::printf("iterations: %d%s, %.1f ms\n", r.icp.iterations,
                r.icp.converged ? "" : " (NOT converged)", ms);
  }
  if (!r.icp.converged) {
    std::fprintf(stderr, "yawscanctl register: did not converge (%zu correspondences)\n",
                 r.icp.correspondences);
    return kFailure;
  }
  return kOk;
}

}  // namespace

void add_register_command(CLI::App& app, Action& action) {
  static RegisterArgs args;
  CLI::App* c = app.add_subcommand(
      "register",
      "register READING onto REFERENCE (modified ICP, paper 000) and print the transform");
  c->add_option("REFERENCE", args.reference, "the model scan (.ply, .pcd, .csv, .3d + .pose)")
      ->required();
  c->add_option("READING", args.reading, "the scan to move onto it")->required();
  c->add_option("--guess", args.guess,
                "reading -> reference: x,y,yaw | x,y,z,roll,pitch,yaw (m, deg) | 16 numbers; "
                "default identity");
  c->add_option("--frame", args.frame,
                "world: the files' points as stored (their poses applied); local: each scan in "
                "its own frame")
      ->check(CLI::IsMember({"world", "local"}))
      ->capture_default_str();
  c->add_option("--mode", args.mode, "modified (paper 000 §3.2) or plain point-to-point ICP")
      ->check(CLI::IsMember({"modified", "plain"}))
      ->capture_default_str();
  c->add_option("--bounds", args.bounds,
                "the guess's error bounds H,V,YAW,TILT (m, m, deg, deg); default 0.3,0.05,5,2, "
                "or 3,0.3,30,5 in the local frame without --guess");
  c->add_option("--sampling-ratio", args.sampling_ratio, "n_sd of the point selection (>= 1)")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  c->add_option("--voxel", args.voxel_m,
                "thin the reading to a point per cube of this edge (m; 0 off, else >= 0.01)")
      ->check(CLI::Range(0.0, 10.0) & !CLI::Range(1e-12, 0.00999))
      ->capture_default_str();
  c->add_option("--model-voxel", args.model_voxel_m, "the same for the reference (m)")
      ->check(CLI::Range(0.0, 10.0) & !CLI::Range(1e-12, 0.00999))
      ->capture_default_str();
  c->add_option("--min-range", args.min_range_m,
                "reading points nearer the scanner unused (m): the robot itself")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  c->add_option("--max-range", args.max_range_m,
                "reading points farther unused (m): no-return values at the range limit")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  c->add_option("--axis", args.axis, "the scanner's turning axis in its frame (z: yawing)")
      ->check(CLI::IsMember({"x", "y", "z"}))
      ->capture_default_str();
  c->add_option("--intensity-epsilon", args.intensity_epsilon,
                "intensity gate (0..1); negative: off")
      ->capture_default_str();
  c->add_option("--max-iterations", args.max_iterations, "ICP iterations at most")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  c->add_option("--update", args.update,
                "each iteration's closed-form step: svd (rigid, the paper's) or plane "
                "(point-to-plane)")
      ->check(CLI::IsMember({"svd", "plane"}))
      ->capture_default_str();
  c->add_option("--start-gate", args.start_gate_m,
                "the size gate's first floor (m), halved at each convergence down to --min-gate")
      ->check(CLI::Range(0.001, 100.0))
      ->capture_default_str();
  c->add_option("--min-gate", args.min_gate_m,
                "the size gate's last floor (m): pairs farther apart dropped once fitted")
      ->check(CLI::Range(0.001, 100.0))
      ->capture_default_str();
  c->add_flag("!--no-accelerate", args.accelerate, "no extrapolated updates (Besl & McKay)");
  c->add_flag("!--no-surface", args.project,
              "match the nearest model sample, not the closest point on its tangent plane");
  c->add_flag("--json", args.json, "one JSON object");
  c->callback([&action] { action = [] { return run_register(args); }; });
}

}  // namespace yawscan::tools
