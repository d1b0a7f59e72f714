// yawscanctl demo: the product on the simulated robot in one command. Starts yawscan-sim on a
// world and yawscand against it, lets the robot drive its scripted route, shows progress, and
// leaves in the output folder what the daemon produced (its configuration, log, telemetry and
// final status, a comparison of its dead reckoning with the truth, the 3D clouds of the drive
// (PLY and 3DTK, world frame) with their accuracy against the true surfaces, and the session
// recording) beside the run's ground_truth/.
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <thread>
#include <variant>

#include "child_process.hpp"
#include "commands.hpp"
#include "yawscan/config/loader.hpp"
#include "yawscan/daemon/control_protocol.hpp"
#include "yawscan/drivers/cloud_files.hpp"
#include "yawscan/drivers/file_io.hpp"
#include "yawscan/drivers/map2d/line_map_files.hpp"
#include "yawscan/eval/cloud_eval.hpp"
#include "yawscan/eval/map2d_eval.hpp"

namespace yawscan::tools {

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

struct DemoOptions {
  std::string world;  // empty: the mode's (drive: office, map2d: bakery)
  std::string mode = "drive";
  std::string out = "yawscan-demo";
  double duration_s = 0.0;  // 0: until the route is done (at most max_s)
  double max_s = 600.0;
  std::uint32_t seed = 1;
  std::string pattern;          // empty: the mode's (drive: yawing, map2d: yawing_top)
  double speed_m_s = 0.0;       // 0: the mode's (drive: 0.5 m/s, issue 6; map2d: 0.2 m/s)
  double turn_deg_s = 30.0;     // the route's turn rate
  double drive_step_deg = 0.0;  // drive turn per LMS line; 0: scanner.drive_step_deg's (1 deg)
  int stream_port = 0;          // the point stream's port on loopback; 0: any free one
  double beta = 3.0;            // reconstruct: CAC's weight in S (3: the coverage of the figures)
  bool recording = true;        // record the session (sessions/)
};

volatile sig_atomic_t g_interrupted = 0;

std::string find_program(const std::string& name, std::initializer_list<const char*> subdirs) {
  const std::string here = executable_dir();
  for (const char* sub : subdirs) {
    const fs::path p = fs::path(here) / sub / name;
    if (fs::exists(p)) return fs::weakly_canonical(p).string();
  }
  return name;  // on PATH (installed)
}

// The last complete JSON line of a file that a child appends to.
nlohmann::json last_json_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty() && line.front() == '{' && line.back() == '}') last = line;
  }
  return last.empty() ? nlohmann::json() : nlohmann::json::parse(last, nullptr, false);
}

nlohmann::json first_json_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (std::getline(in, line) && !line.empty() && line.back() == '}') {
    return nlohmann::json::parse(line, nullptr, false);
  }
  return nlohmann::json();
}

double num(const nlohmann::json& j, const nlohmann::json::json_pointer& p) {
  return j.contains(p) && j[p].is_number() ? j[p].get<double>() : std::nan("");
}

// Scores the run's clouds against the ground truth (as `yawscanctl eval cloud` does) and writes
// accuracy.json; prints the made / uncompensated / rotation-only table.
nlohmann::json evaluate_clouds(const fs::path& clouds_dir, const std::string& truth_dir) {
  std::vector<std::string> paths;
  if (fs::exists(clouds_dir)) {
    for (const auto& e : fs::directory_iterator(clouds_dir)) {
      if (e.path().extension() == ".ply") paths.push_back(e.path().string());
    }
  }
  std::sort(paths.begin(), paths.end());
  auto truth = eval::load_ground_truth(truth_dir);
  if (!truth || paths.empty()) {
    std::printf("demo: no accuracy figures (%s)\n",
                !truth ? truth.error().message.c_str() : "no complete 3D scan");
    return nullptr;
  }
  const eval::CloudEvalConfig config;
  const eval::CloudEvaluator evaluator(std::move(*truth), config);
  std::vector<eval::CloudEval> done;
  nlohmann::json scans = nlohmann::json::array();
  const auto variants = [](const eval::CloudEval& e) {
    nlohmann::json j;
    for (const eval::Variant v : eval::kVariants) {
      const eval::VariantEval& ve = e[v];
      j[eval::variant_name(v)] =
          ve.available ? nlohmann::json{{"rms_m", ve.stats.rms_m}, {"p95_m", ve.stats.p95_m}}
                       : nlohmann::json(nullptr);
    }
    return j;
  };
  for (const std::string& path : paths) {
    auto e = drivers::read_cloud(path).and_then(
        [&](const core::Cloud& c) { return evaluator.evaluate(c); });
    if (!e) continue;
    scans.push_back({{"cloud", fs::path(path).filename().string()},
                     {"points", e->evaluated},
                     {"variants", variants(*e)}});
    done.push_back(std::move(*e));
  }
  if (done.empty()) return nullptr;
  const eval::CloudEval total = eval::combine(done, config);
  std::printf("demo: accuracy of %zu 3D scans against the true surfaces (%zu points):\n",
              done.size(), total.evaluated);
  for (const eval::Variant v : eval::kVariants) {
    const eval::VariantEval& ve = total[v];
    std::printf("demo:   %-14s RMS %6.1f mm   p95 %6.1f mm\n", eval::variant_name(v),
                ve.stats.rms_m * 1000.0, ve.stats.p95_m * 1000.0);
  }
  return {{"scans", scans},
          {"total", {{"points", total.evaluated}, {"variants", variants(total)}}}};
}

int fail(const std::string& why) {
  std::fprintf(stderr, "yawscanctl demo: %s\n", why.c_str());
  return kFailure;
}

// Scores the daemon's 2D line map against the true walls and trajectory (as `yawscanctl eval
// map2d` does), writes map2d/eval.json and prints the figures.
nlohmann::ordered_json evaluate_map2d(const fs::path& map_dir, const std::string& truth_dir) {
  const std::string map_path = (map_dir / "map.json").string();
  auto text = drivers::read_file(map_path);
  auto truth = eval::load_map2d_truth(truth_dir);
  if (!text || !truth) {
    std::printf("demo: no 2D map figures (%s)\n",
                !text ? text.error().message.c_str() : truth.error().message.c_str());
    return nullptr;
  }
  auto file = drivers::map2d::parse_line_map_json(*text, map_path);
  if (!file) {
    std::printf("demo: no 2D map figures (%s)\n", file.error().message.c_str());
    return nullptr;
  }
  const eval::Map2dEvaluator evaluator(std::move(*truth));
  auto e = evaluator.evaluate(file->map);
  if (!e) {
    std::printf("demo: no 2D map figures (%s)\n", e.error().message.c_str());
    return nullptr;
  }
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const eval::Map2dReportItem& item : eval::map2d_report(*e)) {
    std::visit(
        [&](const auto& v) {
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::optional<double>>) {
            j[item.key] = v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
          } else {
            j[item.key] = v;
          }
        },
        item.value);
  }
  (void)drivers::write_file_atomic((map_dir / "eval.json").string(), j.dump(2) + "\n");
  std::printf(
      "demo: 2D line map: %zu features, %.1f m of segments; true walls mapped within 3 cm / 2 deg: "
      "%.3f of %.1f m observable; spurious %.3f\n",
      e->features, e->map_length_m, e->coverage, e->observable_length_m, e->spurious);
  std::printf(
      "demo: trajectory RMS %.3f m with SLAM, %.3f m by odometry alone; final pose NEES %s "
      "(95%% bound %.2f: %s)\n",
      e->slam.rms_m, e->odometry.rms_m,
      e->final_nees ? std::to_string(*e->final_nees).c_str() : "n/a", eval::kNees95Bound3Dof,
      e->consistent ? "consistent" : "NOT consistent");
  return j;
}

// --mode reconstruct: paper 000's autonomous reconstruction, stop and scan, in-process against
// the world (yawscan-sim-reconstruct; the daemon's devices are not in this loop yet), every scan
// served live on the point stream as it is made, then the run scored like `yawscanctl eval
// reconstruct`.
int run_demo_reconstruct(DemoOptions& o) {
  if (o.world.empty()) o.world = "office";
  const fs::path out = fs::absolute(o.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return fail("cannot create " + out.string() + ": " + ec.message());
  const std::string bin = find_program("yawscan-sim-reconstruct", {"sim", "../tools/sim", "."});
  std::printf("demo: world '%s', mode reconstruct, output %s\n", o.world.c_str(),
              out.string().c_str());
  std::fflush(stdout);
  char beta[32];
  std::snprintf(beta, sizeof beta, "%g", o.beta);
  const std::string err = (out / "reconstruct.err").string();
  auto child = ChildProcess::spawn({bin, "--world", o.world, "--out", out.string(), "--beta", beta,
                                    "--stream", "127.0.0.1:" + std::to_string(o.stream_port)},
                                   (out / "reconstruct.log").string(), err);
  if (!child) return fail(child.error().message);
  std::optional<int> code;
  bool told = false;
  while (!(code = child->wait_exit(std::chrono::milliseconds(500)))) {
    if (g_interrupted) child->signal(SIGTERM);
    if (told) continue;
    std::ifstream in(err);
    for (std::string line; !told && std::getline(in, line);) {
      if (line.rfind("stream: ", 0) != 0) continue;
      // Any number of clients may watch: yawscanctl record --stream ADDRESS --out FILE
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
      told = true;
    }
  }
  if (*code != 0)
    return fail("yawscan-sim-reconstruct exited with " + std::to_string(*code) + " (see " +
                (out / "reconstruct.err").string() + ")");
  std::printf("demo: reconstructed; scoring against %s\n", (out / "ground_truth").string().c_str());
  std::fflush(stdout);
  const std::string ctl = (fs::path(executable_dir()) / "yawscanctl").string();
  auto eval = ChildProcess::spawn(
      {ctl, "eval", "reconstruct", "--truth", (out / "ground_truth").string(), out.string()},
      (out / "evaluation.txt").string(), (out / "evaluation.err").string());
  if (!eval) return fail(eval.error().message);
  std::optional<int> ecode;
  while (!(ecode = eval->wait_exit(std::chrono::milliseconds(500)))) {
    if (g_interrupted) eval->signal(SIGTERM);
  }
  if (auto text = drivers::read_file((out / "evaluation.txt").string())) {
    std::printf("%s", text->c_str());
  }
  std::printf("demo: model in %s/clouds, maps in %s/maps, report %s/run.json\n",
              out.string().c_str(), out.string().c_str(), out.string().c_str());
  return *ecode == 0 ? kOk : kFailure;
}

int run_demo(DemoOptions o) {
  const bool map2d = o.mode == "map2d";
  if (o.mode == "reconstruct") {
    ::signal(SIGINT, [](int) { g_interrupted = 1; });
    ::signal(SIGTERM, [](int) { g_interrupted = 1; });
    return run_demo_reconstruct(o);
  }
  if (o.world.empty()) o.world = map2d ? "bakery" : "office";
  if (o.pattern.empty()) o.pattern = map2d ? "yawing_top" : "yawing";
  if (!(o.speed_m_s > 0.0)) o.speed_m_s = map2d ? 0.2 : 0.5;
  if (map2d) o.max_s = 1500.0;  // the bakery route at 0.2 m/s takes ~11 min
  const fs::path out = fs::absolute(o.out);
  std::error_code ec;
  fs::create_directories(out / "run", ec);
  if (ec) return fail("cannot create " + out.string() + ": " + ec.message());
  const std::string sim_bin = find_program("yawscan-sim", {"sim", "../tools/sim", "."});
  const std::string daemon_bin = find_program("yawscand", {"../daemon", "."});

  ::signal(SIGINT, [](int) { g_interrupted = 1; });
  ::signal(SIGTERM, [](int) { g_interrupted = 1; });

  // 1. The simulator: its endpoints on its first line, then a status line a second.
  std::printf("demo: world '%s', mode %s, output %s\n", o.world.c_str(), o.mode.c_str(),
              out.c_str());
  std::vector<std::string> sim_args{sim_bin,
                                    "--world",
                                    o.world,
                                    "--seed",
                                    std::to_string(o.seed),
                                    "--out",
                                    out.string(),
                                    "--status-every",
                                    "1",
                                    "--route-delay",
                                    "3",
                                    "--pattern",
                                    o.pattern,
                                    "--route-speed",
                                    std::to_string(o.speed_m_s),
                                    "--route-turn-deg-s",
                                    std::to_string(o.turn_deg_s)};
  if (o.duration_s > 0) {
    sim_args.push_back("--duration");
    sim_args.push_back(std::to_string(o.duration_s));
  }
  const std::string sim_out = (out / "sim.jsonl").string();
  auto sim = ChildProcess::spawn(sim_args, sim_out, (out / "sim.log").string());
  if (!sim) return fail(sim.error().message);
  nlohmann::json endpoints;
  for (int i = 0; i < 300 && endpoints.is_null(); ++i) {
    if (!sim->running()) break;
    std::this_thread::sleep_for(100ms);  // polling for the simulator's first line
    endpoints = first_json_line(sim_out);
  }
  if (!endpoints.is_object() || !endpoints.contains("lms")) {
    return fail("yawscan-sim did not start (see " + (out / "sim.log").string() + ")");
  }
  std::printf("demo: simulator up: LMS on %s, CAN bus '%s', Modbus %s, GPIO chip '%s'\n",
              endpoints.value("lms", "?").c_str(), endpoints.value("can_bus", "?").c_str(),
              endpoints.value("modbus", "?").c_str(), endpoints.value("gpio_chip", "?").c_str());

  // 2. The daemon, configured for the simulator.
  config::YawscanConfig c;
  const std::string socket = (out / "run" / "control.sock").string();
  c.daemon.control_socket = socket;
  c.lms.device = endpoints.value("lms", "");
  c.can.backend = config::CanBackend::kUser;
  c.can.interface = endpoints.value("can_bus", "sim");
  c.gpio.backend = config::GpioBackend::kUser;
  c.gpio.chip = endpoints.value("gpio_chip", "sim");
  const std::string modbus = endpoints.value("modbus", "127.0.0.1:502");
  c.servo.transport = config::ModbusTransport::kTcp;
  c.servo.host = modbus.substr(0, modbus.rfind(':'));
  c.servo.port = std::stoi(modbus.substr(modbus.rfind(':') + 1));
  // The scanner: 1 deg per line at 75 Hz, a 4.8 s yawing scan (paper 001); the simulated robot's
  // mount as calibrated (its systematic errors, from the simulator).
  c.scanner.pattern = o.pattern == "yawing_top" ? config::ScanPatternName::kYawingTop
                                                : config::ScanPatternName::kYawing;
  if (o.drive_step_deg > 0.0) c.scanner.drive_step_deg = o.drive_step_deg;
  const nlohmann::json mount = endpoints.value("mount", nlohmann::json::object());
  c.scanner.drive_x_m = mount.value("drive_x_m", c.scanner.drive_x_m);
  c.scanner.drive_y_m = mount.value("drive_y_m", c.scanner.drive_y_m);
  c.scanner.drive_z_m = mount.value("drive_z_m", c.scanner.drive_z_m);
  c.scanner.axis_roll_deg = mount.value("axis_roll_deg", 0.0);
  c.scanner.axis_pitch_deg = mount.value("axis_pitch_deg", 0.0);
  c.scanner.lms_z_m = mount.value("lms_z_m", c.scanner.lms_z_m);
  c.scanner.range_bias_m = mount.value("range_bias_m", 0.0);
  // Dead reckoning from the route's start: the clouds come out in the world frame.
  c.base.initial_x_m = num(endpoints, nlohmann::json::json_pointer("/start/x_m"));
  c.base.initial_y_m = num(endpoints, nlohmann::json::json_pointer("/start/y_m"));
  c.base.initial_yaw_deg = num(endpoints, nlohmann::json::json_pointer("/start/yaw_deg"));
  if (map2d) {  // the map, not the clouds (a session replay makes them again if wanted)
    c.map2d.enabled = true;
    c.map2d.out_dir = (out / "map2d").string();
  } else {
    c.clouds.out_dir = (out / "clouds").string();
    c.clouds.formats = {config::CloudFormatName::kPly, config::CloudFormatName::k3dtk};
  }
  c.recording.enabled = o.recording;
  c.recording.dir = (out / "sessions").string();
  c.stream.port = o.stream_port;
  const std::string config_path = (out / "yawscand.yaml").string();
  if (auto ok = drivers::write_file_atomic(config_path, config::to_yaml(c)); !ok) {
    return fail(ok.error().message);
  }
  auto daemon =
      ChildProcess::spawn({daemon_bin, "--config", config_path}, (out / "yawscand.out").string(),
                          (out / "yawscand.log").string());
  if (!daemon) return fail(daemon.error().message);
  nlohmann::json status;
  for (int i = 0; i < 300; ++i) {
    if (!daemon->running()) break;
    auto r = daemon::control_call(socket, {{"cmd", "status"}}, 1000ms);
    if (r && r->value("ok", false)) {
      status = *r;
      break;
    }
    std::this_thread::sleep_for(100ms);  // polling for the daemon's control socket
  }
  if (status.is_null()) {
    return fail("yawscand did not start (see " + (out / "yawscand.log").string() + ")");
  }
  std::printf("demo: yawscand %s up (pid %d); driving the route\n",
              status.value("version", "?").c_str(), daemon->pid());
  if (status.contains("stream") && status["stream"].contains("address")) {
    // Any number of clients may watch: yawscanctl record --stream ADDRESS --out FILE
    std::printf("stream: %s\n", status["stream"]["address"].get<std::string>().c_str());
  }
  std::fflush(stdout);

  // 3. Run: telemetry every 0.5 s, progress every 2 s, until the route is done.
  std::ofstream telemetry(out / "telemetry.csv");
  telemetry << "t_s,lms_scans,drive_deg,drive_deg_s,clock_locked,odom_x_m,odom_y_m,odom_yaw_deg,"
               "odom_distance_m,drive_hz,wheels_hz,gyro_hz\n";
  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::json truth;
  int tick = 0;
  using P = nlohmann::json::json_pointer;
  for (;;) {
    std::this_thread::sleep_for(500ms);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (auto r = daemon::control_call(socket, {{"cmd", "status"}}, 1000ms); r && (*r)["ok"] == true)
      status = *r;
    truth = last_json_line(sim_out);
    char row[512];
    std::snprintf(
        row, sizeof row, "%.2f,%.0f,%.3f,%.2f,%d,%.4f,%.4f,%.3f,%.3f,%.1f,%.1f,%.1f\n", t,
        num(status, P("/devices/lms/scans")), num(status, P("/assembler/drive/angle_deg")),
        num(status, P("/assembler/drive/speed_deg_s")),
        status.contains(P("/assembler/drive/clock/locked")) &&
            status[P("/assembler/drive/clock/locked")] == true,
        num(status, P("/assembler/odometry/x_m")), num(status, P("/assembler/odometry/y_m")),
        num(status, P("/assembler/odometry/yaw_deg")),
        num(status, P("/assembler/odometry/distance_m")),
        num(status, P("/devices/can/frames/drive/rate_hz")),
        num(status, P("/devices/can/frames/wheels/rate_hz")),
        num(status, P("/devices/can/frames/gyro/rate_hz")));
    telemetry << row << std::flush;
    if (++tick % 4 == 0) {
      std::printf(
          "demo: %5.0f s  route %3.0f%%  LMS lines %6.0f  drive %5.1f deg/s (%s)  "
          "odometry %.2f m driven  3D scans %.0f%s\n",
          t, 100.0 * num(truth, P("/route/progress")), num(status, P("/devices/lms/scans")),
          num(status, P("/assembler/drive/speed_deg_s")),
          status.contains(P("/assembler/drive/clock/locked")) &&
                  status[P("/assembler/drive/clock/locked")] == true
              ? "clock locked"
              : "aligning clock",
          num(status, P("/assembler/odometry/distance_m")),
          num(status, P("/assembler/scans/scans")),
          map2d ? ("  map features " +
                   std::to_string(static_cast<long>(num(status, P("/map2d/features")))))
                      .c_str()
                : "");
      std::fflush(stdout);
    }
    const bool route_done = truth.contains(P("/route/done")) && truth[P("/route/done")] == true;
    if (route_done || !sim->running() || !daemon->running() || g_interrupted || t > o.max_s) break;
  }

  // 4. Stop both; the simulator writes the ground truth as it stops.
  (void)drivers::write_file_atomic((out / "status.json").string(), status.dump(2) + "\n");
  daemon->signal(SIGTERM);
  const auto daemon_exit = daemon->wait_exit(10s);
  sim->signal(SIGTERM);
  const auto sim_exit = sim->wait_exit(30s);
  truth = last_json_line(sim_out);

  // The daemon's dead reckoning starts at the route's start pose (base.initial_*): world frame.
  const double ex = num(status, P("/assembler/odometry/x_m")) - num(truth, P("/truth/x_m"));
  const double ey = num(status, P("/assembler/odometry/y_m")) - num(truth, P("/truth/y_m"));
  nlohmann::json summary = {
      {"world", o.world},
      {"duration_s", num(truth, P("/t_s"))},
      {"route_done", truth.contains(P("/route/done")) && truth[P("/route/done")] == true},
      {"lms_scans", num(status, P("/devices/lms/scans"))},
      {"scans_3d", num(status, P("/assembler/scans/scans"))},
      {"latency_ms", status.contains(P("/assembler/scans/latency_ms"))
                         ? status[P("/assembler/scans/latency_ms")]
                         : nlohmann::json(nullptr)},
      {"distance_m", num(status, P("/assembler/odometry/distance_m"))},
      {"odometry_end_error_m", std::hypot(ex, ey)},
      {"stream", status.value("stream", nlohmann::json(nullptr))},
      {"daemon_exit", daemon_exit ? nlohmann::json(*daemon_exit) : nlohmann::json(nullptr)},
      {"simulator_exit", sim_exit ? nlohmann::json(*sim_exit) : nlohmann::json(nullptr)},
  };
  if (map2d) {
    summary["map2d"] = evaluate_map2d(out / "map2d", endpoints.value("ground_truth", ""));
  } else {
    const nlohmann::json accuracy =
        evaluate_clouds(out / "clouds", endpoints.value("ground_truth", ""));
    summary["accuracy"] = accuracy.is_null() ? nlohmann::json(nullptr) : accuracy["total"];
    if (!accuracy.is_null()) {
      (void)drivers::write_file_atomic((out / "accuracy.json").string(), accuracy.dump(2) + "\n");
    }
  }
  (void)drivers::write_file_atomic((out / "summary.json").string(), summary.dump(2) + "\n");
  std::printf(
      "demo: done after %.0f s: %.0f LMS scans, %.2f m driven, dead reckoning %.3f m off "
      "the truth at the end\n",
      num(truth, P("/t_s")), num(status, P("/devices/lms/scans")),
      num(status, P("/assembler/odometry/distance_m")), std::hypot(ex, ey));
  std::printf(
      "demo: results in %s: %s, sessions/ (for `yawscanctl replay` and `map2d --session`), "
      "summary.json, status.json, telemetry.csv, yawscand.yaml, yawscand.log, sim.jsonl; ground "
      "truth in %s\n",
      out.c_str(),
      map2d ? "map2d/ (map.json, map.svg, map.png, eval.json)"
            : "clouds/ (scanNNN.ply, .3d, .pose), accuracy.json",
      endpoints.value("ground_truth", "?").c_str());
  const bool ok = daemon_exit == 0 && sim_exit == 0 && !g_interrupted;
  return ok ? kOk : kFailure;
}

}  // namespace

void add_demo_command(CLI::App& app, Action& action) {
  static DemoOptions opts;
  CLI::App* demo = app.add_subcommand(
      "demo", "run the product on the simulated robot: yawscan-sim and yawscand, one command");
  demo->add_option("--world", opts.world,
                   "a shipped world (box, corridor, office, bakery) or a file (default: office; "
                   "bakery for map2d)");
  demo->add_option("--mode", opts.mode, "drive (scan while driving the route); map2d, reconstruct")
      ->check(CLI::IsMember({"drive", "map2d", "reconstruct"}))
      ->capture_default_str();
  demo->add_option("--out", opts.out, "output folder (created)")->capture_default_str();
  demo->add_option("--duration", opts.duration_s,
                   "stop after S seconds (default: the route's end)");
  demo->add_option("--seed", opts.seed, "the simulator's seed")->capture_default_str();
  demo->add_option("--speed", opts.speed_m_s,
                   "drive the route at this speed (m/s; default 0.5, map2d 0.2: a virtual scan "
                   "every ~0.5 m)");
  demo->add_option("--turn-rate", opts.turn_deg_s, "turn at this rate on the route (deg/s)")
      ->capture_default_str();
  demo->add_option("--drive-step", opts.drive_step_deg,
                   "drive turn per LMS line (deg; default 1: a yawing-top scan in 2.4 s; 2: in "
                   "1.2 s, a virtual scan every 0.6 m at 0.5 m/s)")
      ->check(CLI::Range(0.05, 10.0));
  demo->add_flag("!--no-recording", opts.recording,
                 "do not record the session (sessions/; the recorder's ring costs ~28 MiB)");
  demo->add_option("--stream-port", opts.stream_port,
                   "the point stream's TCP port on 127.0.0.1 (0: any free one, printed as "
                   "`stream: HOST:PORT`)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  demo->add_option("--beta", opts.beta,
                   "reconstruct: CAC's weight in the scanning coverage (small: fast, large: "
                   "detailed)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  demo->add_option("--pattern", opts.pattern,
                   "yawing (360 deg scans; the default) or yawing_top (180 deg; map2d's default)")
      ->check(CLI::IsMember({"yawing", "yawing_top"}));
  demo->callback([&action] { action = [] { return run_demo(opts); }; });
}

}  // namespace yawscan::tools
