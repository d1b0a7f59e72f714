// yawscanctl: the command-line tool for yawscand's configuration and control (git-like
// subcommands, --help on each).
#include <cstdio>

#include "commands.hpp"
#include "yawscan/daemon/daemon.hpp"

int main(int argc, char** argv) {
  using namespace yawscan::tools;
  CLI::App app{"yawscanctl: configure and control yawscand"};
  app.require_subcommand(1);
  app.set_version_flag("-V,--version", std::string("yawscanctl ") + yawscan::daemon::version());
  app.footer("Exit codes: 0 success, 1 failure, 2 usage error, 3 invalid configuration.");
  Action action;
  add_config_commands(app, action);
  add_status_command(app, action);
  add_lms_commands(app, action);
  add_drive_commands(app, action);
  add_base_commands(app, action);
  add_demo_command(app, action);
  add_replay_command(app, action);
  add_eval_commands(app, action);
  add_map2d_command(app, action);
  add_record_command(app, action);
  add_stream_commands(app, action);
  add_scan_commands(app, action);
  add_counters_command(app, action);
  add_register_command(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kOk : kUsage;
  }
  return action ? action() : kUsage;
}
