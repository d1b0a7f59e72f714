// yawscanctl replay SESSION [--out DIR] [--format F]... [--set K=V]... [--stream HOST:PORT
// [--wait-clients N]] [--speed X] [--repeat N] [--json]: re-runs a recorded session through the
// daemon's own assembler offline, writes its clouds and, with --stream, serves its points as the
// daemon does (daemon/session_replay.hpp).
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "yawscan/daemon/session_replay.hpp"

namespace yawscan::tools {

namespace {

struct ReplayArgs {
  std::string session;
  std::string out;
  std::vector<std::string> formats;
  std::vector<std::string> set;
  std::string stream;
  int wait_clients = 0;
  int wait_timeout_s = 60;
  double speed = 0.0;
  int repeat = 1;
  bool json = false;
};

int run_replay(const ReplayArgs& a) {
  daemon::ReplayOptions o;
  o.out_dir = a.out;
  o.assignments = a.set;
  o.serve = a.stream;
  o.wait_clients = a.wait_clients;
  o.wait_timeout = std::chrono::seconds(a.wait_timeout_s);
  o.speed = a.speed;
  o.repeat = a.repeat;
  o.on_listening = [](const std::string& endpoint) {
    std::printf("stream: %s\n", endpoint.c_str());
    std::fflush(stdout);
  };
  for (const std::string& name : a.formats) {
    auto f = core::formats::parse_cloud_format(name);
    if (!f) {
      std::fprintf(stderr, "yawscanctl replay: %s\n", f.error().message.c_str());
      return kUsage;
    }
    o.formats.push_back(*f);
  }
  auto r = daemon::replay_session(a.session, o);
  if (!r) {
    std::fprintf(stderr, "yawscanctl replay: %s\n", r.error().message.c_str());
    return kFailure;
  }
  const double speed = r->replay_s > 0 ? r->session_s / r->replay_s : 0.0;
  if (a.json) {
    nlohmann::json j = {
        {"session", a.session}, {"records", r->records},     {"steps", r->steps},
        {"lines", r->lines},    {"points", r->points},       {"scans", r->scans},
        {"lost", r->lost},      {"session_s", r->session_s}, {"replay_s", r->replay_s},
        {"speed", speed},       {"out_dir", r->out_dir},     {"files", r->files}};
    if (!r->stream.empty()) {
      j["stream"] = {{"address", r->stream},
                     {"points", r->streamed_points},
                     {"dropped_blocks", r->stream_dropped_blocks}};
    }
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf(
        "session: %s\nrecords: %llu\nlines: %llu\npoints: %llu\nscans: %llu\n", a.session.c_str(),
        static_cast<unsigned long long>(r->records), static_cast<unsigned long long>(r->lines),
        static_cast<unsigned long long>(r->points), static_cast<unsigned long long>(r->scans));
    std::printf("session_s: %.3f\nreplay_s: %.3f\nspeed: %.1fx real time\nout_dir: %s\n",
                r->session_s, r->replay_s, speed, r->out_dir.c_str());
    for (const auto& f : r->files) std::printf("file: %s\n", f.c_str());
    if (!r->stream.empty()) {
      std::printf("streamed_points: %llu\nstream_dropped_blocks: %llu\n",
                  static_cast<unsigned long long>(r->streamed_points),
                  static_cast<unsigned long long>(r->stream_dropped_blocks));
    }
  }
  if (r->lost > 0) {
    std::fprintf(stderr,
                 "yawscanctl replay: warning: the recorder dropped %llu records; these clouds "
                 "can differ from the daemon's\n",
                 static_cast<unsigned long long>(r->lost));
  }
  return kOk;
}

}  // namespace

void add_replay_command(CLI::App& app, Action& action) {
  static ReplayArgs args;
  CLI::App* c = app.add_subcommand(
      "replay", "re-run a recorded session through the assembler offline (identical clouds)");
  c->add_option("SESSION", args.session, "a session directory (recording.dir/...) or its .yss")
      ->required();
  c->add_option("--out", args.out, "where the clouds go (default: the recording's clouds.out_dir)");
  c->add_option("--format", args.formats,
                "ply, ply_ascii, pcd, pcd_ascii, 3dtk, 3dtk_reflectance, csv (repeatable; default: "
                "the recording's clouds.formats)");
  c->add_option("--set", args.set,
                "key.path=value: change the recording's configuration for this replay, e.g. "
                "scanner.range_bias_m=0.02 (repeatable)");
  c->add_option("--stream", args.stream,
                "serve the replayed points on the point stream at HOST:PORT (port 0: any free "
                "one; the line `stream: HOST:PORT` says which)");
  c->add_option("--wait-clients", args.wait_clients,
                "with --stream: start once this many clients subscribed")
      ->check(CLI::Range(0, 1024));
  c->add_option("--wait-timeout", args.wait_timeout_s, "seconds to wait for them (default 60)")
      ->check(CLI::Range(1, 3600));
  c->add_option("--speed", args.speed,
                "0: as fast as the machine goes (default); 1: the session's own pace")
      ->check(CLI::Range(0.0, 10000.0));
  c->add_option("--repeat", args.repeat, "replay the session N times (default 1)")
      ->check(CLI::Range(1, 100000));
  c->add_flag("--json", args.json, "one JSON object instead of key: value lines");
  c->callback([&action] { action = [] { return run_replay(args); }; });
}

}  // namespace yawscan::tools
