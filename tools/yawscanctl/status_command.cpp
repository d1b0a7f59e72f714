// yawscanctl status [--json] and counters [--prefix P] [--json]: ask the running daemon over
// its control socket.
#include <algorithm>
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "daemon_call.hpp"
#include "yawscan/daemon/control_protocol.hpp"

namespace yawscan::tools {

namespace {

std::string cpus_text(const nlohmann::json& cpus) {
  if (!cpus.is_array() || cpus.empty()) return "any";
  std::string s;
  for (const auto& c : cpus) s += (s.empty() ? "" : ",") + std::to_string(c.get<int>());
  return s;
}

void print_human(const nlohmann::json& s) {
  const auto& cfg = s["config"];
  const auto& reload = cfg["last_reload"];
  std::printf("yawscand %s  pid %d  up %.1f s\n", s.value("version", "?").c_str(),
              s.value("pid", 0), s.value("uptime_s", 0.0));
  std::printf("config: %s (generation %d%s)\n", cfg.value("file", "?").c_str(),
              cfg.value("generation", 0), reload.value("ok", true) ? "" : ", last reload REFUSED");
  if (cfg.contains("unsaved") && !cfg["unsaved"].empty()) {
    std::string keys;
    for (const auto& a : cfg["unsaved"]) keys += (keys.empty() ? "" : ", ") + a.get<std::string>();
    std::printf("        set by `config apply`, not in the file: %s\n", keys.c_str());
  }
  const auto& mem = s["memory"];
  std::printf("memory: %s, %d MiB heap pre-faulted\n",
              mem.value("locked", false) ? "locked"
                                         : ("not locked: " + mem.value("lock_error", "")).c_str(),
              mem.value("heap_prefaulted_mib", 0));
  const auto& wd = s["watchdog"];
  if (wd.value("enabled", false)) {
    std::printf("watchdog: every %.0f ms, %llu sent%s\n", wd.value("interval_us", 0.0) / 1000.0,
                static_cast<unsigned long long>(wd.value("sent", 0ULL)),
                wd["stalled"].empty() ? "" : ", NOT FED (stalled threads)");
  } else {
    std::printf("watchdog: not requested by systemd\n");
  }
  if (s.contains("devices") && s["devices"].contains("lms")) {
    const auto& l = s["devices"]["lms"];
    const auto& u = l["unit"];
    std::printf("lms: %s %s", l.value("state", "?").c_str(), l.value("device", "?").c_str());
    if (l.value("state", "") == "streaming" && u.is_object()) {
      std::printf(" (%s, %d baud, %s %s)", u.value("type", "?").c_str(), u.value("baud", 0),
                  u.value("variant", "?").c_str(), u.value("units", "?").c_str());
    }
    std::printf(
        "\n     scans %llu, checksum errors %llu, resyncs %llu, stalls %llu, reconnects %llu\n",
        static_cast<unsigned long long>(l.value("scans", 0ULL)),
        static_cast<unsigned long long>(l.value("checksum_errors", 0ULL)),
        static_cast<unsigned long long>(l.value("resyncs", 0ULL)),
        static_cast<unsigned long long>(l.value("stalls", 0ULL)),
        static_cast<unsigned long long>(l.value("reconnects", 0ULL)));
    if (!l.value("error", "").empty())
      std::printf("     last error: %s\n", l.value("error", "").c_str());
  }
  if (s.contains("devices") && s["devices"].contains("servo")) {
    const auto& v = s["devices"]["servo"];
    std::printf("servo: %s %s", v.value("state", "?").c_str(), v.value("peer", "?").c_str());
    if (v["enabled"].is_boolean() && v["actual_speed_deg_s"].is_number()) {
      std::printf(" (drive %s, %.1f deg/s of %.1f, %.1f C, fault %s)",
                  v["enabled"].get<bool>() ? "enabled" : "disabled",
                  v["actual_speed_deg_s"].get<double>(), v.value("set_point_deg_s", 0.0),
                  v.value("temperature_c", 0.0), v.value("fault", "?").c_str());
    }
    std::printf("\n     polls %llu, timeouts %llu, faults %llu, reconnects %llu\n",
                static_cast<unsigned long long>(v.value("polls", 0ULL)),
                static_cast<unsigned long long>(v.value("timeouts", 0ULL)),
                static_cast<unsigned long long>(v.value("faults", 0ULL)),
                static_cast<unsigned long long>(v.value("reconnects", 0ULL)));
    if (!v.value("error", "").empty())
      std::printf("     last error: %s\n", v.value("error", "").c_str());
  }
  if (s.contains("devices") && s["devices"].contains("can")) {
    const auto& c = s["devices"]["can"];
    const auto& f = c["frames"];
    auto hz = [&](const char* kind) {
      return f.contains(kind) ? f[kind].value("rate_hz", 0.0) : 0.0;
    };
    std::printf("can: %s %s%s: drive %.0f Hz, wheels %.0f Hz, gyro %.0f Hz\n",
                c.value("state", "?").c_str(), c.value("bus", "?").c_str(),
                c.value("silent", false) ? " (silent)" : "", hz("drive"), hz("wheels"), hz("gyro"));
    std::printf("     silences %llu, reopens %llu, drive frames lost %llu\n",
                static_cast<unsigned long long>(c.value("silences", 0ULL)),
                static_cast<unsigned long long>(c.value("reopens", 0ULL)),
                static_cast<unsigned long long>(f.contains("drive") ? f["drive"].value("lost", 0ULL)
                                                                    : 0ULL));
    if (!c.value("error", "").empty())
      std::printf("     last error: %s\n", c.value("error", "").c_str());
  }
  if (s.contains("devices") && s["devices"].contains("gpio")) {
    const auto& g = s["devices"]["gpio"];
    std::printf("gpio: %s %s, index edges %llu\n", g.value("state", "?").c_str(),
                g.value("chip", "?").c_str(),
                static_cast<unsigned long long>(g.value("edges", 0ULL)));
    if (!g.value("error", "").empty())
      std::printf("     last error: %s\n", g.value("error", "").c_str());
  }
  if (s.contains("assembler") && s["assembler"].is_object()) {
    const auto& d = s["assembler"]["drive"];
    const auto& k = d["clock"];
    const auto& i = d["index"];
    std::printf(
        "drive: %.2f deg, %.1f deg/s; clock %s, drift %.1f ppm; index checked %llu, "
        "mismatches %llu, missing %llu\n",
        d.value("angle_deg", 0.0), d.value("speed_deg_s", 0.0),
        k.value("locked", false) ? "locked" : "aligning", k.value("drift_ppm", 0.0),
        static_cast<unsigned long long>(i.value("checked", 0ULL)),
        static_cast<unsigned long long>(i.value("mismatches", 0ULL)),
        static_cast<unsigned long long>(i.value("missing", 0ULL)));
    const auto& o = s["assembler"]["odometry"];
    std::printf("odometry: x %.3f m, y %.3f m, yaw %.1f deg, %.2f m driven\n", o.value("x_m", 0.0),
                o.value("y_m", 0.0), o.value("yaw_deg", 0.0), o.value("distance_m", 0.0));
    const auto& sc = s["assembler"]["scans"];
    const auto u = [&](const char* key) {
      return static_cast<unsigned long long>(sc.value(key, 0ULL));
    };
    std::printf(
        "3D scans: %llu finished (%llu partial), %llu points from %llu lines; dropped lines: "
        "%llu no drive, %llu no pose; latency p99 %.2f ms\n",
        u("scans"), u("partial_scans"), u("points"), u("lines_used"), u("lines_no_drive"),
        u("lines_no_pose"), sc.contains("latency_ms") ? sc["latency_ms"].value("p99", 0.0) : 0.0);
    if (sc.value("paused", false)) {
      std::printf("3D scanning STOPPED (`yawscanctl scan start` resumes): %llu lines paused\n",
                  u("lines_paused"));
    }
  }
  if (s.contains("clouds") && s["clouds"].is_object()) {
    const auto& c = s["clouds"];
    std::printf(
        "clouds: %llu written to %s, %llu failed%s\n",
        static_cast<unsigned long long>(c.value("written", 0ULL)),
        c.value("out_dir", std::string()).empty() ? "(not written)"
                                                  : c.value("out_dir", "").c_str(),
        static_cast<unsigned long long>(c.value("failed", 0ULL)),
        c["last_error"].is_string() ? (": " + c["last_error"].get<std::string>()).c_str() : "");
  }
  if (s.contains("recording") && s["recording"].is_object()) {
    const auto& r = s["recording"];
    std::printf("recording: %s, %llu records, %llu lost\n", r.value("path", "?").c_str(),
                static_cast<unsigned long long>(r.value("records", 0ULL)),
                static_cast<unsigned long long>(r.value("lost", 0ULL)));
  }
  std::printf("\n%-10s %-6s %4s %-6s %9s %10s %8s %8s %17s %s\n", "thread", "policy", "prio",
              "cpus", "period", "cycles", "overruns", "missed", "latency avg/max", "state");
  for (const auto& t : s["threads"]) {
    const auto& lat = t["latency_us"];
    char latency[32];
    std::snprintf(latency, sizeof latency, "%.0f/%.0f us", lat.value("avg", 0.0),
                  lat.value("max", 0.0));
    std::printf("%-10s %-6s %4d %-6s %7dus %10llu %8llu %8llu %17s %s\n",
                t.value("name", "?").c_str(), t.value("policy", "?").c_str(),
                t.value("priority", 0), cpus_text(t["cpus"]).c_str(), t.value("period_us", 0),
                static_cast<unsigned long long>(t.value("cycles", 0ULL)),
                static_cast<unsigned long long>(t.value("overruns", 0ULL)),
                static_cast<unsigned long long>(t.value("missed_deadlines", 0ULL)), latency,
                t.value("stalled", false) ? "STALLED"
                                          : (t.value("running", false) ? "running" : "stopped"));
  }
  std::printf("\n%-16s %8s %6s %12s %10s %s\n", "ring", "capacity", "size", "pushed", "dropped",
              "when full");
  for (const auto& r : s["rings"]) {
    std::printf("%-16s %8llu %6llu %12llu %10llu %s\n", r.value("name", "?").c_str(),
                static_cast<unsigned long long>(r.value("capacity", 0ULL)),
                static_cast<unsigned long long>(r.value("size", 0ULL)),
                static_cast<unsigned long long>(r.value("pushed", 0ULL)),
                static_cast<unsigned long long>(r.value("dropped", 0ULL)),
                r.value("full_policy", "").c_str());
  }
}

}  // namespace

void add_status_command(CLI::App& app, Action& action) {
  static DaemonCallOptions opts;
  opts.timeout_ms = 2000;
  CLI::App* status =
      app.add_subcommand("status", "show the running daemon's threads, rings and counters");
  add_daemon_options(status, opts);
  status->callback([&action] {
    action = [] {
      const auto reply = call_daemon(opts, {{"cmd", "status"}}, "status");
      if (!reply) return static_cast<int>(kFailure);
      if (opts.json) {
        std::printf("%s\n", reply->dump(2).c_str());
      } else {
        print_human(*reply);
      }
      return static_cast<int>(kOk);
    };
  });
}

void add_counters_command(CLI::App& app, Action& action) {
  static DaemonCallOptions opts;
  static std::string prefix;
  opts.timeout_ms = 2000;
  CLI::App* counters = app.add_subcommand(
      "counters", "every number of the running daemon's status, one dotted key per line");
  counters->add_option("-p,--prefix", prefix,
                       "only the keys starting with it (rings., threads.assembler., devices.can.)");
  add_daemon_options(counters, opts);
  counters->callback([&action] {
    action = [] {
      nlohmann::json request = {{"cmd", "counters"}};
      if (!prefix.empty()) request["prefix"] = prefix;
      const auto reply = call_daemon(opts, request, "counters");
      if (!reply) return static_cast<int>(kFailure);
      if (opts.json) {
        std::printf("%s\n", reply->dump(2).c_str());
        return static_cast<int>(kOk);
      }
      const nlohmann::json& c = (*reply)["counters"];
      std::size_t width = 0;
      for (const auto& [key, value] : c.items()) width = std::max(width, key.size());
      for (const auto& [key, value] : c.items()) {
        std::printf("%-*s %s\n", static_cast<int>(width), key.c_str(), value.dump().c_str());
      }
      return static_cast<int>(kOk);
    };
  });
}

}  // namespace yawscan::tools
