// yawscanctl scan start|stop|status|pattern|save: the running daemon's 3D scanning over its
// control socket: stop and resume it (servo set point and LMS lines), switch the pattern and the
// LMS resolution, and save the latest finished scan.
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "commands.hpp"
#include "daemon_call.hpp"
#include "yawscan/core/formats/cloud_format.hpp"

namespace yawscan::tools {

namespace {

struct ScanOptions : DaemonCallOptions {
  std::string pattern;
  std::string variant;
  std::string dir;
  std::vector<std::string> formats;
};

// The member `key` of `j` with one decimal, "-" when it is missing or not a number.
std::string number(const nlohmann::json& j, const char* key) {
  const nlohmann::json v = j.value(key, nlohmann::json());
  if (!v.is_number()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v.get<double>());
  return buf;
}

unsigned long long count(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number_unsigned() ? j[key].get<unsigned long long>() : 0ULL;
}

void print_state(const nlohmann::json& s) {
  std::printf("scanning: %s\n",
              s.value("paused", false) ? "STOPPED (`yawscanctl scan start` resumes)" : "running");
  std::printf("pattern %s, variant %s (configuration generation %d)\n",
              s.value("pattern", "?").c_str(), s.value("variant", "?").c_str(),
              s.value("generation", 0));
  if (s.value("servo", nlohmann::json()).is_string()) {
    std::printf("servo: %s, set point %s deg/s (scanning speed %s deg/s)\n",
                s.value("servo", "?").c_str(), number(s, "set_point_deg_s").c_str(),
                number(s, "scanning_speed_deg_s").c_str());
  } else {
    std::printf("servo: disabled (servo.enabled: false)\n");
  }
  if (s.contains("lines_used")) {
    std::printf("drive %s deg/s; LMS lines %llu used, %llu paused; %llu 3D scans finished\n",
                number(s, "drive_speed_deg_s").c_str(), count(s, "lines_used"),
                count(s, "lines_paused"), count(s, "scans"));
  }
}

int run(const ScanOptions& o, const std::string& action) {
  nlohmann::json request;
  if (action == "save") {
    request = {{"cmd", "save"}};
    // The daemon's working directory is not ours: a relative directory is made absolute here.
    if (!o.dir.empty())
      request["dir"] = std::filesystem::absolute(o.dir).lexically_normal().string();
    if (!o.formats.empty()) request["formats"] = o.formats;
  } else {
    request = {{"cmd", "scan"}, {"action", action}};
    if (action == "pattern") {
      if (o.pattern.empty() && o.variant.empty()) {
        std::fprintf(stderr, "yawscanctl scan pattern: give a PATTERN, --variant, or both\n");
        return kUsage;
      }
      if (!o.pattern.empty()) request["pattern"] = o.pattern;
      if (!o.variant.empty()) request["variant"] = o.variant;
    }
  }
  nlohmann::json r;
  if (const int rc = call_daemon(o, request, "scan " + action, r); rc != kOk) return rc;
  const nlohmann::json* reply = &r;
  if (o.json) {
    std::printf("%s\n", reply->dump(2).c_str());
  } else if (action == "save") {
    std::printf("scan %llu (%llu points) saved:\n", count(*reply, "index"),
                count(*reply, "points"));
    for (const auto& f : reply->value("files", nlohmann::json::array())) {
      std::printf("  %s\n", f.get<std::string>().c_str());
    }
  } else {
    if (action == "pattern") {
      std::printf("%s\n", reply->value("restarted", false)
                              ? "the pipeline was restarted with the new pattern"
                              : "nothing to restart: already in force");
    }
    print_state(*reply);
    if (action == "pattern" && reply->contains("note")) {
      std::printf("%s\n", reply->value("note", "").c_str());
    }
  }
  return kOk;
}

}  // namespace

void add_scan_commands(CLI::App& app, Action& action) {
  static std::map<std::string, ScanOptions> opts;  // per subcommand: its own default timeout
  CLI::App* scan = app.add_subcommand(
      "scan", "the running daemon's 3D scanning: start, stop, status, pattern, save");
  scan->require_subcommand(1);
  auto add = [&](const char* name, const char* help, int timeout_ms) {
    CLI::App* c = scan->add_subcommand(name, help);
    ScanOptions& o = opts[name];
    o.timeout_ms = timeout_ms;
    add_daemon_options(c, o);
    c->callback([&action, &o, name] { action = [&o, name] { return run(o, name); }; });
    return c;
  };
  add("status", "scanning or stopped, the servo's set point, the pattern and LMS variant", 3000);
  add("start", "resume scanning: the servo back to the scanning speed, LMS lines used again", 3000);
  add("stop", "stop scanning: the servo's set point 0, LMS lines taken but not used", 3000);
  CLI::App* pattern =
      add("pattern",
          "switch the running daemon's scanner.pattern and/or lms.variant (the pipeline restarts; "
          "not written to the file)",
          30000);
  pattern->add_option("PATTERN", opts["pattern"].pattern,
                      "yawing (360 deg scans) or yawing_top (180 deg)");
  pattern->add_option("--variant", opts["pattern"].variant,
                      "the LMS angle x resolution: 180x1, 180x0.5, 100x1, 100x0.5, 100x0.25");
  CLI::App* save =
      add("save",
          "write the latest finished 3D scan (scanNNN.*) to a directory, by default clouds.out_dir",
          10000);
  save->add_option("--dir", opts["save"].dir, "where to write (default: clouds.out_dir)");
  save->add_option(
      "--format", opts["save"].formats,
      "a format, repeatable (default: clouds.formats): " + core::formats::cloud_format_names());
}

}  // namespace yawscan::tools
