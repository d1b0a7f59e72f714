// yawscan-sim: the simulated robot in a world — the LMS 291 on a pty, the scanDrive, amplifier,
// GPIO chip and base — fed by the world in real time. Prints one JSON line with every endpoint
// and the ground-truth folder, then a status line every --status-every seconds, until SIGTERM or
// SIGINT or --duration seconds; then writes the ground truth (docs/worlds.md) and exits.
#include <poll.h>
#include <signal.h>
#include <sys/signalfd.h>

#include <CLI/CLI.hpp>

#include <cstdio>

#include "yawscan/sim/sim_clock.hpp"
#include "yawscan/sim/simulation.hpp"

int main(int argc, char** argv) {
  using namespace yawscan;
  CLI::App app{"yawscan-sim: the simulated robot, its devices and a world"};
  sim::SimulationConfig c;
  double duration_s = 0.0, status_every_s = 0.0;
  std::string pattern = "yawing", mode = "scripted";
  app.add_option("--world", c.world, "a shipped world (box, corridor, office, bakery) or a file")
      ->capture_default_str();
  app.add_option("--seed", c.seed, "seed of every random process")->capture_default_str();
  app.add_option("--out", c.out_dir, "output folder: ground_truth/ and the LMS pty link")
      ->capture_default_str();
  app.add_option("--duration", duration_s, "stop after S seconds (0: until stopped)");
  app.add_option("--name", c.name, "the CAN bus's and the GPIO chip's names")
      ->capture_default_str();
  app.add_option("--lms-link", c.lms_link, "symlink to the LMS pty (default OUT/lms291)");
  app.add_option("--modbus-port", c.modbus_port, "servo amplifier on 127.0.0.1:PORT (0: any)")
      ->capture_default_str();
  app.add_option("--pattern", pattern, "yawing (vertical fan, 360 deg) or yawing_top (fan up)")
      ->check(CLI::IsMember({"yawing", "yawing_top"}))
      ->capture_default_str();
  app.add_option("--route-speed", c.route_speed_m_s, "drive the route at this speed (m/s)");
  app.add_option("--route-turn-deg-s", c.route_turn_deg_s, "turn at this rate on the route");
  app.add_option("--axis-roll-deg", c.axis_roll_deg, "tilt of the drive axis about x (error)");
  app.add_option("--axis-pitch-deg", c.axis_pitch_deg, "tilt of the drive axis about y (error)");
  app.add_option("--range-bias-m", c.range_bias_m, "the LMS's range error (measured - true)");
  app.add_option("--mode", mode, "scripted (drive the route) or commands (velocity commands)")
      ->check(CLI::IsMember({"scripted", "commands"}))
      ->capture_default_str();
  app.add_option("--route-delay", c.route_delay_s, "stand still S seconds before the route")
      ->capture_default_str();
  app.add_option("--status-every", status_every_s, "print a JSON status line every S seconds");
  CLI11_PARSE(app, argc, argv);
  c.pattern = pattern == "yawing" ? core::ScanPattern::kYawing : core::ScanPattern::kYawingTop;
  c.scripted = mode == "scripted";

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  const int sfd = ::signalfd(-1, &signals, SFD_CLOEXEC);

  auto s = sim::Simulation::open(c);
  if (!s) {
    std::fprintf(stderr, "yawscan-sim: %s\n", s.error().message.c_str());
    return 1;
  }
  sim::Simulation& sim = **s;
  sim.start();
  std::printf("%s\n", sim.endpoints().dump().c_str());
  std::fflush(stdout);
  const core::MonoTime t0 = sim::sim_now();
  double next_status = status_every_s;
  for (;;) {
    pollfd p{sfd, POLLIN, 0};
    if (::poll(&p, 1, 20) > 0) break;
    const double t = core::to_seconds(sim::sim_now() - t0);
    if (duration_s > 0 && t >= duration_s) break;
    if (status_every_s > 0 && t >= next_status) {
      next_status += status_every_s;
      std::printf("%s\n", sim.status().dump().c_str());
      std::fflush(stdout);
    }
  }
  const nlohmann::json last = sim.status();
  if (auto ok = sim.stop(); !ok) {
    std::fprintf(stderr, "yawscan-sim: ground truth: %s\n", ok.error().message.c_str());
    return 1;
  }
  std::printf("%s\n", last.dump().c_str());
  std::fprintf(stderr, "yawscan-sim: stopped after %.1f s; ground truth in %s\n",
               last.value("t_s", 0.0), sim.endpoints().value("ground_truth", "?").c_str());
  return 0;
}
