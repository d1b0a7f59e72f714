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
  CLI11_PARSE(app, argc, argv);

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  sim::FixedRoom room;
  sim::LmsDeviceConfig config;
  config.power_on_baud = static_cast<drivers::lms::Baud>(baud);
  config.units = units == "mm" ? drivers::lms::Units::kMm : drivers::lms::Units::kCm;
  auto pty = sim::LmsPty::open(config, room, link);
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
  std::fprintf(stderr, "yawscan-sim-lms: %llu scans sent, %llu dropped, %llu bytes in, %llu out\n",
               static_cast<unsigned long long>(c.scans_sent),
               static_cast<unsigned long long>(c.scans_dropped),
               static_cast<unsigned long long>(c.bytes_in),
               static_cast<unsigned long long>(c.bytes_out));
  return 0;
}
