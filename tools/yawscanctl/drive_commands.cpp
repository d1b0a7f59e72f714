// yawscanctl drive status|enable|disable|reset|speed: the scanDrive's servo amplifier, through the
// running daemon (which owns the Modbus link) over its control socket.
#include <cmath>
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "daemon_call.hpp"

namespace yawscan::tools {

namespace {

struct DriveOptions : DaemonCallOptions {
  double deg_s = 0.0;
};

std::string number(const nlohmann::json& v) {
  if (!v.is_number()) return "?";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v.get<double>());
  return buf;
}

void print_status(const nlohmann::json& s) {
  std::printf("servo: %s  %s\n", s.value("state", "?").c_str(), s.value("peer", "?").c_str());
  const auto& bits = s["bits"];
  if (bits.is_object()) {
    std::string flags;
    for (const char* b : {"ready", "at_speed", "moving", "warning", "limited"}) {
      if (bits.value(b, false)) flags += std::string(flags.empty() ? "" : ", ") + b;
    }
    std::printf("  drive %s%s%s\n", bits.value("enabled", false) ? "enabled" : "disabled",
                flags.empty() ? "" : "; ", flags.c_str());
    std::printf("  set point %s deg/s, actual %s deg/s, temperature %s C\n",
                number(s["set_point_deg_s"]).c_str(), number(s["actual_speed_deg_s"]).c_str(),
                number(s["temperature_c"]).c_str());
    std::printf("  fault %d (%s)\n", s.value("fault_code", 0), s.value("fault", "?").c_str());
  } else {
    std::printf("  no status read yet; set point %s deg/s, drive %s when connected\n",
                number(s["set_point_deg_s"]).c_str(),
                s.value("enable_requested", false) ? "enabled" : "disabled");
  }
  std::printf("  polls %llu, poll failures %llu, timeouts %llu, faults %llu, reconnects %llu\n",
              static_cast<unsigned long long>(s.value("polls", 0ULL)),
              static_cast<unsigned long long>(s.value("poll_failures", 0ULL)),
              static_cast<unsigned long long>(s.value("timeouts", 0ULL)),
              static_cast<unsigned long long>(s.value("faults", 0ULL)),
              static_cast<unsigned long long>(s.value("reconnects", 0ULL)));
  if (!s.value("error", "").empty())
    std::printf("  last error: %s\n", s.value("error", "").c_str());
}

int run(const DriveOptions& o, const std::string& action) {
  nlohmann::json request = {{"cmd", "drive"}, {"action", action}};
  if (action == "speed") {
    if (!std::isfinite(o.deg_s)) {
      std::fprintf(stderr, "yawscanctl drive speed: the speed must be a finite number\n");
      return kUsage;
    }
    request["deg_s"] = o.deg_s;
  }
  const auto reply = call_daemon(o, request, "drive " + action);
  if (!reply) return kFailure;
  if (o.json) {
    std::printf("%s\n", reply->dump(2).c_str());
  } else if (action == "status") {
    print_status(*reply);
  } else if (action == "speed") {
    std::printf("set point %.1f deg/s\n", o.deg_s);
  } else if (action == "reset") {
    std::printf("fault reset sent; the drive is disabled until `yawscanctl drive enable`\n");
  } else {
    std::printf("drive %sd\n", action.c_str());
  }
  return kOk;
}

}  // namespace

void add_drive_commands(CLI::App& app, Action& action) {
  static DriveOptions opts;
  CLI::App* drive = app.add_subcommand(
      "drive", "the scanDrive's servo amplifier, through the running daemon's Modbus link");
  drive->require_subcommand(1);
  auto add = [&](const char* name, const char* help) {
    CLI::App* c = drive->add_subcommand(name, help);
    add_daemon_options(c, opts);
    c->callback([&action, name] { action = [name] { return run(opts, name); }; });
    return c;
  };
  add("status", "the amplifier's state, set point, actual speed, temperature, fault and counters");
  add("enable", "switch the power stage on (refused while a fault is latched)");
  add("disable", "switch the power stage off (the drive runs down)");
  add("reset", "clear a latched fault (the drive stays disabled until `drive enable`)");
  CLI::App* speed =
      add("speed", "set the speed set point, deg/s (signed; |v| <= servo.max_speed_deg_s)");
  speed->add_option("DEG_PER_S", opts.deg_s, "speed set point in deg/s; negative turns backwards")
      ->required();
}

}  // namespace yawscan::tools
