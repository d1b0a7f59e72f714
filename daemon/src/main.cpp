// yawscand: the daemon's entry point. Parses the command line, loads the configuration and
// runs the Daemon; configuration errors exit 3 with one FILE:LINE:COL line per problem.
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <cstdio>

#include "yawscan/config/loader.hpp"
#include "yawscan/daemon/daemon.hpp"
#include "yawscan/daemon/logging.hpp"

int main(int argc, char** argv) {
  using namespace yawscan;
  CLI::App app{
      "yawscand: real-time 3D laser scanning daemon (SICK LMS 291 on a turning scanDrive)"};
  std::string config_path = "/etc/yawscand/yawscand.yaml";
  bool check = false;
  app.add_option("-c,--config", config_path, "configuration file (YAML, docs/config.md)")
      ->capture_default_str();
  app.add_flag("--check", check, "validate the configuration and exit (0 valid, 3 invalid)");
  app.set_version_flag("-V,--version", std::string("yawscand ") + daemon::version());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  auto config = config::load_config_file(config_path);
  if (!config) {
    std::fputs(config::to_string(config.error()).c_str(), stderr);
    return 3;
  }
  if (check) {
    std::printf("%s: valid\n", config_path.c_str());
    return 0;
  }
  daemon::setup_logging(config->log.level);
  daemon::Daemon d(config_path, std::move(*config));
  return d.run();
}
