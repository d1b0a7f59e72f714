// yawscan-sim-robot: the simulated scanDrive (encoder on the user-space CAN bus, servo amplifier
// on Modbus TCP or RTU, index pulse and enable/lamp lines on a user-space GPIO chip) and robot
// base. Prints one JSON line with its endpoints, then a JSON status line (ground truth and
// counters) every --status-every seconds, until SIGTERM/SIGINT. Faults on a schedule.
#include <poll.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>

#include "yawscan/sim/sim_clock.hpp"
#include "yawscan/sim/sim_robot.hpp"

namespace {

using namespace yawscan;

// A fault that is on for `for_s` out of every `every_s` seconds (never when every_s is 0).
struct Schedule {
  double every_s = 0.0;
  double for_s = 0.0;
  bool on(double t) const { return every_s > 0.0 && std::fmod(t, every_s) >= every_s - for_s; }
};

nlohmann::json status_json(sim::SimRobot& r, double t) {
  const auto d = r.drive().counters();
  const auto b = r.base().counters();
  const auto p = r.base().pose();
  const auto h = r.hub().counters();
  const auto m = r.servo().counters();
  const auto g = r.gpio().counters();
  return {{"t_s", t},
          {"drive",
           {{"angle_deg", d.angle_deg},
            {"frames", d.frames},
            {"index_pulses", d.index_pulses},
            {"index_suppressed", d.index_suppressed},
            {"restarts", d.restarts},
            {"enabled", r.servo().enabled()},
            {"set_point_deg_s", r.servo().set_point_deg_s()},
            {"enable_line", r.gpio().output(r.config().enable_line)},
            {"lamp_line", r.gpio().output(r.config().lamp_line)}}},
          {"base",
           {{"x_m", p.x_m},
            {"y_m", p.y_m},
            {"yaw_rad", p.yaw_rad},
            {"z_m", p.z_m},
            {"roll_rad", p.roll_rad},
            {"pitch_rad", p.pitch_rad},
            {"v_m_s", p.v_m_s},
            {"omega_rad_s", p.omega_rad_s},
            {"commands", b.commands},
            {"command_timeouts", b.command_timeouts},
            {"estop", b.estop_latched}}},
          {"can",
           {{"nodes", h.nodes},
            {"delivered", h.delivered},
            {"lost", h.lost},
            {"silenced", h.silenced}}},
          {"modbus", {{"served", m.requests_served}, {"ignored", m.requests_ignored}}},
          {"gpio", {{"events_sent", g.events_sent}, {"events_lost", g.events_lost}}}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"yawscan-sim-robot: the simulated scanDrive and robot base"};
  sim::SimRobotConfig c;
  std::string modbus = "tcp";
  app.add_option("--bus", c.bus, "user-space CAN bus name (can.interface)")->capture_default_str();
  app.add_option("--gpio-chip", c.gpio_chip, "user-space GPIO chip name (gpio.chip)")
      ->capture_default_str();
  app.add_option("--modbus", modbus, "servo amplifier transport: tcp or rtu")
      ->check(CLI::IsMember({"tcp", "rtu"}))
      ->capture_default_str();
  app.add_option("--modbus-port", c.servo.port, "tcp: port on 127.0.0.1 (0: any free one)")
      ->capture_default_str();
  app.add_option("--modbus-link", c.servo.link_path, "rtu: symlink to the amplifier's pty");
  app.add_option("--slave-id", c.servo.slave_id, "Modbus slave id")->capture_default_str();
  app.add_option("--ticks", c.drive.ticks_per_rev, "encoder ticks per revolution")
      ->capture_default_str();
  app.add_option("--clock-start-us", c.drive.clock_start_us,
                 "the drive clock at start (4294000000: wraps after ~1 s)")
      ->capture_default_str();
  app.add_option("--drift-ppm", c.drive.drift_ppm, "the drive clock runs fast by this")
      ->capture_default_str();
  app.add_option("--bus-delay-us", c.drive.bus_delay_us,
                 "latch-to-wire delay of each encoder frame (scan_drive.clock_min_delay_us)")
      ->capture_default_str();
  app.add_option("--jitter-us", c.drive.jitter_us, "bus delay per encoder frame, up to this")
      ->capture_default_str();
  app.add_option("--index-at-deg", c.drive.index_at_deg, "index pulse position vs. count 0")
      ->capture_default_str();
  app.add_option("--seed", c.seed, "seed of every random process")->capture_default_str();
  double loss = 0.0;
  Schedule silent, modbus_timeout, index_missing, restart;
  double status_every = 0.0;
  app.add_option("--can-loss", loss, "probability that a CAN frame is lost")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--silent-every", silent.every_s, "the CAN bus goes silent every S seconds ...");
  app.add_option("--silent-for", silent.for_s, "... for this long");
  app.add_option("--modbus-timeout-every", modbus_timeout.every_s,
                 "the amplifier stops answering every S seconds ...");
  app.add_option("--modbus-timeout-for", modbus_timeout.for_s, "... for this long");
  app.add_option("--index-missing-every", index_missing.every_s,
                 "the index pulse is missing every S seconds ...");
  app.add_option("--index-missing-for", index_missing.for_s, "... for this long");
  app.add_option("--restart-every", restart.every_s, "the drive reboots every S seconds");
  app.add_option("--status-every", status_every, "print a JSON status line every S seconds");
  CLI11_PARSE(app, argc, argv);
  c.servo.transport = modbus == "rtu" ? sim::ModbusServoServerConfig::Transport::kRtu
                                      : sim::ModbusServoServerConfig::Transport::kTcp;
  c.drive.seed = c.seed;
  c.base.seed = c.seed + 1;
  restart.for_s = 0.01;

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  const int sfd = ::signalfd(-1, &signals, SFD_CLOEXEC);

  auto robot = sim::SimRobot::open(c);
  if (!robot) {
    std::fprintf(stderr, "yawscan-sim-robot: %s\n", robot.error().message.c_str());
    return 1;
  }
  sim::SimRobot& r = **robot;
  r.hub().set_loss(loss);
  r.start();
  nlohmann::json endpoints = {{"can_bus", c.bus}, {"gpio_chip", c.gpio_chip}};
  if (modbus == "tcp") {
    endpoints["modbus_tcp"] = {{"host", "127.0.0.1"}, {"port", r.servo().port()}};
  } else {
    endpoints["modbus_rtu"] = r.servo().device_path();
  }
  std::printf("%s\n", endpoints.dump().c_str());
  std::fflush(stdout);

  const core::MonoTime t0 = sim::sim_now();
  double next_status = status_every;
  bool was_restart = false;
  for (;;) {
    pollfd p{sfd, POLLIN, 0};
    if (::poll(&p, 1, 10) > 0) break;
    const double t = core::to_seconds(sim::sim_now() - t0);
    r.hub().set_silent(silent.on(t));
    r.servo().set_silent(modbus_timeout.on(t));
    r.drive().set_index_missing(index_missing.on(t));
    const bool now_restart = restart.on(t);
    if (now_restart && !was_restart) r.drive().restart();
    was_restart = now_restart;
    if (status_every > 0.0 && t >= next_status) {
      next_status += status_every;
      std::printf("%s\n", status_json(r, t).dump().c_str());
      std::fflush(stdout);
    }
  }
  r.stop();
  std::fprintf(stderr, "yawscan-sim-robot: %s\n",
               status_json(r, core::to_seconds(sim::sim_now() - t0)).dump().c_str());
  return 0;
}
