// yawscan-sim-lms: the simulated LMS 291 alone, on a pseudo-terminal, in a fixed room. Prints
// one JSON line with its pty path, then serves until SIGTERM/SIGINT. (yawscan-sim, with the
// world, the robot and every device, grows from this.)
#include <signal.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>

#include "yawscan/sim/lms_pty.hpp"

int main(int argc, char** argv) {
  using namespace yawscan;
  CLI::App app{"yawscan-sim-lms: a simulated SICK LMS 291 on a pseudo-terminal"};
  std::string link;
  std::uint32_t baud = 9600;
  std::string units = "cm";
  app.add_option("--link", link, "also reach the pty through this symlink (e.g. /tmp/lms291)");
  app.add_option("--baud", baud, "baud at power-up (a unit left at 38400 by its last user)")
      ->check(CLI::IsMember({9600, 19200, 38400, 500000}))
      ->capture_default_str();
  app.add_option("--units", units, "cm or mm at power-up")
      ->check(CLI::IsMember({"cm", "mm"}))
      ->capture_default_str();
  sim::LmsFaults faults;
  app.add_option("--flip", faults.flip_probability,
                 "probability that a byte sent has a bit flipped")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--drop", faults.drop_probability, "probability that a byte sent is lost")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--garbage-every", faults.garbage_every_s,
                 "a burst of random bytes between telegrams every S seconds");
  app.add_option("--stall-every", faults.stall_every_s,
                 "the scan stream stops every S seconds ...");
  app.add_option("--stall-for", faults.stall_for_s, "... for this many seconds");
  app.add_option("--dazzle", faults.dazzle_fraction, "fraction of values reported dazzled")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--no-return", faults.no_return_fraction,
                 "fraction of values reported as no return")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--unplug-every", faults.unplug_every_s, "the pty vanishes every S seconds ...");
  app.add_option("--unplug-for", faults.unplug_for_s,
                 "... for this many seconds, then a new one appears at --link");
  app.add_option("--seed", faults.seed, "seed of every random fault")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (faults.stall_for_s >= faults.stall_every_s && faults.stall_every_s > 0) {
    std::fprintf(stderr, "yawscan-sim-lms: --stall-for must be shorter than --stall-every\n");
    return 2;
  }

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  sim::FixedRoom room;
  sim::LmsDeviceConfig config;
  config.power_on_baud = static_cast<drivers::lms::Baud>(baud);
  config.units = units == "mm" ? drivers::lms::Units::kMm : drivers::lms::Units::kCm;
  auto pty = sim::LmsPty::open(config, room, link, faults);
  if (!pty) {
    std::fprintf(stderr, "yawscan-sim-lms: %s\n", pty.error().message.c_str());
    return 1;
  }
  (*pty)->start();
  std::printf(
      "%s\n",
      nlohmann::json{{"lms", (*pty)->path()}, {"lms_pty", (*pty)->slave_path()}, {"baud", baud}}
          .dump()
          .c_str());
  std::fflush(stdout);
  int sig = 0;
  sigwait(&signals, &sig);
  (*pty)->stop();
  const auto c = (*pty)->counters();
  auto n = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  std::fprintf(
      stderr,
      "yawscan-sim-lms: %llu scans sent, %llu dropped (line busy), %llu stalled; bytes %llu in, "
      "%llu out, %llu flipped, %llu lost; %llu garbage bursts, %llu unplugs\n",
      n(c.scans_sent), n(c.scans_dropped), n(c.scans_stalled), n(c.bytes_in), n(c.bytes_out),
      n(c.bytes_flipped), n(c.bytes_dropped), n(c.garbage_bursts), n(c.unplugs));
  return 0;
}
