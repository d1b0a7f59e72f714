// yawscanctl base status|velocity|stop|estop|release: the robot base on CAN, through the running
// daemon (which sends the velocity command as the base's heartbeat) over its control socket.
#include <cmath>
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "daemon_call.hpp"

namespace yawscan::tools {

namespace {

struct BaseOptions : DaemonCallOptions {
  double v_m_s = 0.0;
  double omega_rad_s = 0.0;
};

void print_status(const nlohmann::json& c) {
  std::printf("can: %s  %s (%s)\n", c.value("state", "?").c_str(), c.value("bus", "?").c_str(),
              c.value("silent", false) ? "silent" : "talking");
  for (const auto& [kind, f] : c["frames"].items()) {
    std::printf("  %-8s %8.1f Hz  frames %llu, lost %llu, malformed %llu\n", kind.c_str(),
                f.value("rate_hz", 0.0), static_cast<unsigned long long>(f.value("frames", 0ULL)),
                static_cast<unsigned long long>(f.value("lost", 0ULL)),
                static_cast<unsigned long long>(f.value("malformed", 0ULL)));
  }
  const auto& b = c["base"];
  std::printf("  command v %.3f m/s, omega %.3f rad/s; estop %s, command timeout %s\n",
              b["command"].value("v_m_s", 0.0), b["command"].value("omega_rad_s", 0.0),
              b.value("estop", false) ? "LATCHED" : "no",
              b.value("command_timeout", false) ? "yes" : "no");
  if (!c.value("error", "").empty())
    std::printf("  last error: %s\n", c.value("error", "").c_str());
}

int run(const BaseOptions& o, const std::string& action) {
  nlohmann::json request = {{"cmd", "base"}, {"action", action}};
  if (action == "velocity") {
    if (!std::isfinite(o.v_m_s) || !std::isfinite(o.omega_rad_s)) {
      std::fprintf(stderr, "yawscanctl base velocity: both values must be finite numbers\n");
      return kUsage;
    }
    request["v_m_s"] = o.v_m_s;
    request["omega_rad_s"] = o.omega_rad_s;
  }
  const auto reply = call_daemon(o, request, "base " + action);
  if (!reply) return kFailure;
  if (o.json) {
    std::printf("%s\n", reply->dump(2).c_str());
  } else if (action == "status") {
    print_status((*reply)["can"]);
  } else if (action == "velocity") {
    std::printf("velocity %.3f m/s, %.3f rad/s (after clamping)\n", reply->value("v_m_s", 0.0),
                reply->value("omega_rad_s", 0.0));
  } else {
    std::printf("base: %s sent\n", action.c_str());
  }
  return kOk;
}

}  // namespace

void add_base_commands(CLI::App& app, Action& action) {
  static BaseOptions opts;
  CLI::App* base = app.add_subcommand("base", "the robot base on CAN, through the running daemon");
  base->require_subcommand(1);
  auto add = [&](const char* name, const char* help) {
    CLI::App* c = base->add_subcommand(name, help);
    add_daemon_options(c, opts);
    c->callback([&action, name] { action = [name] { return run(opts, name); }; });
    return c;
  };
  add("status", "the CAN bus: frame rates, losses, the command being sent, estop");
  CLI::App* v = add("velocity",
                    "drive at V m/s and OMEGA rad/s (clamped to base.max_*); the daemon repeats it "
                    "every base.command_period_ms until changed");
  v->add_option("V", opts.v_m_s, "forward speed, m/s")->required();
  v->add_option("OMEGA", opts.omega_rad_s, "yaw rate, rad/s, counter-clockwise positive")
      ->required();
  add("stop", "velocity 0 (the base brakes; the heartbeat goes on)");
  add("estop", "emergency stop: the base brakes and stays stopped until `base release`");
  add("release", "release a latched emergency stop");
}

}  // namespace yawscan::tools
