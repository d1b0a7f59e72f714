// yawscan-sim-reconstruct: paper 000's autonomous reconstruction on the simulated robot, stop and
// scan (sim/reconstruct_run.hpp): scans, masks, registers, maps, chooses the next position (the
// paper's planner or the nearest-frontier baseline), drives there, and repeats until the
// topological map has no open tree. Writes the run to --out (sim/reconstruct_files.hpp) and
// prints one JSON line per scan, then the run's summary; with --stream, serves every scan live on
// the point stream (sim/reconstruct_stream.hpp).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "yawscan/sim/reconstruct_files.hpp"
#include "yawscan/sim/reconstruct_run.hpp"
#include "yawscan/sim/reconstruct_stream.hpp"
#include "yawscan/sim/world/world_loader.hpp"

int main(int argc, char** argv) {
  using namespace yawscan;
  CLI::App app{"yawscan-sim-reconstruct: autonomous 3D reconstruction on the simulated robot"};
  std::string world_name = "office", out = "yawscan-reconstruct", strategy = "paper";
  core::reconstruct::ReconstructionConfig loop;
  sim::ReconstructRunConfig run_config;
  bool hex_maps = true, no_intensity = false, perfect = false;
  app.add_option("--world", world_name, "world name or YAML file")->capture_default_str();
  app.add_option("--out", out, "output directory")->capture_default_str();
  app.add_option("--strategy", strategy, "paper (paper 000 §4.2) or frontier (the baseline)")
      ->check(CLI::IsMember({"paper", "frontier"}))
      ->capture_default_str();
  app.add_option("--beta", loop.hex_map.beta, "CAC's weight in S (small: fast, large: detailed)")
      ->capture_default_str();
  app.add_option("--max-scans", loop.max_scans, "a safety stop")->capture_default_str();
  app.add_option("--max-leg", loop.max_leg_m,
                 "drive at most this far before the next scan (m; 0: the whole path)")
      ->capture_default_str();
  app.add_flag("!--no-drive-scans", run_config.scan_while_driving,
               "no scans on the way (stop and scan alone; none to localise by while driving)");
  app.add_option("--localise-every", loop.localise_every_m,
                 "register a scan made on the way once the odometry ran this far since the last "
                 "accepted registration (m; 0: every one)")
      ->capture_default_str();
  app.add_option("--reliable-range", loop.planner.reliable_range_m)->capture_default_str();
  app.add_option("--max-range", loop.planner.max_range_m)->capture_default_str();
  app.add_option("--min-gain", loop.planner.min_gain)->capture_default_str();
  app.add_option("--line-range", loop.hex_map.line_range_m,
                 "virtual lines for HAC and CAC end this far from their cell (0: the map's edge)")
      ->capture_default_str();
  app.add_option("--scan-cost", loop.planner.scan_cost_m,
                 "a scan's time as metres driven: eq. 3 weighs a position r away by "
                 "scan_cost / (r + scan_cost); 0: not at all")
      ->capture_default_str();
  std::string go_back = "nearest";
  app.add_option("--go-back", go_back,
                 "from a dead end to the nearest kept candidate (nearest: paper 000 §6.2), to "
                 "the one with the largest gain per way (gain: eq. 3's weight), or that also "
                 "before the current node's best when worth more (worth)")
      ->check(CLI::IsMember({"nearest", "gain", "worth"}))
      ->capture_default_str();
  app.add_option("--way-decay", loop.planner.way_decay_per_m,
                 "> 0: eq. 3 weighs a position d away by exp(-way_decay * d) instead (1/m)")
      ->capture_default_str();
  app.add_option("--gain-saturation", loop.planner.gain_saturation,
                 "ranking positions, a gain counts at most this much (0: no limit)")
      ->capture_default_str();
  app.add_option("--explore-gain", loop.planner.explore_gain,
                 "while a position with this gain is left, pass over those with less "
                 "(exploration before detail; 0: off)")
      ->capture_default_str();
  bool by_line = false;
  app.add_flag("--plan-by-line", by_line,
               "the planner's ways by the straight line, not the mobility grid's paths");
  app.add_option("--seed", run_config.seed, "the beams' noise")->capture_default_str();
  std::string serve;
  int wait_clients = 0, wait_timeout_s = 60;
  app.add_option("--stream", serve,
                 "serve every scan live on the point stream at HOST:PORT (port 0: any free one, "
                 "printed as `stream: HOST:PORT` on stderr)");
  app.add_option("--wait-clients", wait_clients,
                 "with --stream: start once this many clients subscribed")
      ->capture_default_str();
  app.add_option("--wait-timeout", wait_timeout_s, "seconds to wait for them")
      ->capture_default_str();
  app.add_option("--beams", run_config.scan.beams,
                 "beams per line over 180 deg (361: 0.5 deg, 181: 1 deg)")
      ->capture_default_str();
  app.add_option("--lines", run_config.scan.lines, "lines per turn (720: one per 0.5 deg)")
      ->capture_default_str();
  app.add_option("--odometry-scale-error", run_config.odometry_scale_error)->capture_default_str();
  app.add_option("--odometry-yaw-error", run_config.odometry_yaw_error_rad_m, "rad per metre")
      ->capture_default_str();
  app.add_flag("!--no-hex-maps", hex_maps, "skip maps/hex_mapNNN.png");
  app.add_flag("--perfect-localisation", perfect,
               "an exact odometry and no registration: the planner measured alone");
  app.add_flag("--no-intensity", no_intensity, "registration without the intensity gate");
  double intensity_epsilon = core::reconstruct::loop_registration().icp.intensity_epsilon;
  app.add_option("--intensity-epsilon", intensity_epsilon,
                 "the intensity gate |I_model - I_reading| (0..1)")
      ->capture_default_str();
  std::string update =
      loop.registration.icp.update == core::registration::IcpUpdate::kSvd ? "svd" : "plane";
  app.add_option("--update", update,
                 "the ICP's update: plane (point-to-plane) or svd (the paper's)")
      ->check(CLI::IsMember({"plane", "svd"}))
      ->capture_default_str();
  app.add_option("--start-gate", loop.registration.icp.start_gate_m,
                 "the ICP size gate's first floor (m; IcpConfig::start_gate_m)")
      ->capture_default_str();
  app.add_option("--max-rmse", loop.max_rmse_m, "a registration with a larger RMS is refused (m)")
      ->capture_default_str();
  app.add_option("--model-scans", loop.model_scans, "scans registered against")
      ->capture_default_str();
  app.add_option("--coarse-voxel", loop.coarse_voxel_m,
                 "the coarse pass thins the reading to cubes of this edge (m; 0: one pass)")
      ->capture_default_str();
  app.add_option("--drive-reference", loop.drive_reference_m,
                 "a refused scan is registered again with the last accepted scan made on the way "
                 "within this distance (m; 0: never)")
      ->capture_default_str();
  app.add_option("--max-iterations", loop.registration.icp.max_iterations)->capture_default_str();
  app.add_option("--min-range", loop.registration.selection.min_range_m)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  loop.registration.icp.update =
      update == "svd" ? core::registration::IcpUpdate::kSvd : core::registration::IcpUpdate::kPlane;

  auto world = sim::world::load_named_world(world_name);
  if (!world) {
    std::fprintf(stderr, "yawscan-sim-reconstruct: %s\n", world.error().message.c_str());
    return 2;
  }
  loop.planner.go_back = go_back == "gain"    ? core::reconstruct::GoBack::kGainPerWay
                         : go_back == "worth" ? core::reconstruct::GoBack::kWhenWorthMore
                                              : core::reconstruct::GoBack::kNearest;
  loop.strategy = strategy == "paper" ? core::reconstruct::Strategy::kPaper
                                      : core::reconstruct::Strategy::kFrontier;
  sim::span_walls(loop, *world);
  run_config.scan.line_period_s = sim::lms_line_period_s(run_config.scan.beams);
  sim::match_scan(loop.hex_map, run_config.scan);
  loop.plan_by_path = !by_line;
  loop.registration.use_intensity = !no_intensity;
  loop.registration.icp.intensity_epsilon = intensity_epsilon;
  if (perfect) {
    loop.register_scans = false;
    run_config.odometry_scale_error = run_config.odometry_yaw_error_rad_m = 0.0;
    run_config.scan_while_driving = false;  // nothing to localise by
  }
  std::unique_ptr<sim::ReconstructStream> stream;
  if (!serve.empty()) {
    auto opened = sim::ReconstructStream::open(
        serve, wait_clients, std::chrono::seconds(wait_timeout_s), [](const std::string& e) {
          std::fprintf(stderr, "stream: %s\n", e.c_str());
          std::fflush(stderr);
        });
    if (!opened) {
      std::fprintf(stderr, "yawscan-sim-reconstruct: --stream: %s\n",
                   opened.error().message.c_str());
      return opened.error().code == core::ErrorCode::kInvalidArgument ? 2 : 1;
    }
    stream = std::move(*opened);
  }
  const sim::world::RayCaster caster(*world);
  core::reconstruct::Reconstruction reconstruction(loop);
  std::vector<sim::Picture> pictures;
  const auto t0 = std::chrono::steady_clock::now();
  const sim::ReconstructRun run = sim::run_reconstruction(
      caster, reconstruction, run_config,
      [&](const sim::ScanRecord& r) {
        if (hex_maps) pictures.push_back(sim::hex_map_picture(reconstruction.last_hex_map()));
        const Eigen::Vector3d e = r.registered.translation() - r.truth.translation();
        nlohmann::json j = {{"scan", r.step.scan},
                            {"x_m", r.truth.translation().x()},
                            {"y_m", r.truth.translation().y()},
                            {"error_m", e.norm()},
                            {"decision", r.step.done ? "stop" : to_string(r.step.plan.decision)}};
        if (!r.step.done) j["target"] = {r.step.plan.target.x(), r.step.plan.target.y()};
        std::printf("%s\n", j.dump().c_str());
        std::fflush(stdout);
      },
      [&](const core::Cloud& c) {
        if (stream) stream->publish(c);
      });
  if (stream) stream->finish(std::chrono::seconds(10));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (auto ok = sim::write_reconstruction(out, reconstruction, run, *world, pictures, wall); !ok) {
    std::fprintf(stderr, "yawscan-sim-reconstruct: %s\n", ok.error().message.c_str());
    return 1;
  }
  // The scans registered on the way: how many were accepted, and how far from the truth.
  std::size_t accepted = 0;
  double error_sum = 0.0, error_max = 0.0;
  for (const sim::LocalisationRecord& l : run.localisations) {
    if (!l.localisation.registered) continue;
    const double e = (l.localisation.pose.translation() - l.truth.translation()).head<2>().norm();
    ++accepted;
    error_sum += e;
    error_max = std::max(error_max, e);
  }
  nlohmann::json summary = {
      {"scans", run.scans.size()},
      {"drive_scans", run.drive_scans},
      {"sonar_stops", run.sonar_stops},
      {"replans", run.replans},
      {"legs_cut", run.legs_cut},
      {"retreats", run.retreats},
      {"localisations_tried", run.localisations.size()},
      {"localisations_accepted", accepted},
      {"localisation_error_mean_m", accepted ? error_sum / double(accepted) : 0.0},
      {"localisation_error_max_m", error_max},
      {"path_m", run.path_m},
      {"sim_time_s", run.time_s},
      {"wall_time_s", wall},
      {"stopped_by_itself", run.stopped_by_itself},
      {"stop_reason", core::reconstruct::to_string(run.stop_reason)},
      {"out", out}};
  std::printf("%s\n", summary.dump().c_str());
  return 0;
}
