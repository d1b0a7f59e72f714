// yawscanctl record: subscribes to the daemon's point stream and writes what arrives, at the end
// and atomically, as one cloud file (.ply, .pcd, .csv) or one 3DTK scan per completed scan (.3d:
// DIR/scanNNN.3d + .pose). The accumulation is drivers/stream/stream_recorder.hpp.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "stream_common.hpp"
#include "yawscan/drivers/clock.hpp"
#include "yawscan/drivers/cloud_files.hpp"
#include "yawscan/drivers/stream/stream_meter.hpp"
#include "yawscan/drivers/stream/stream_recorder.hpp"

namespace yawscan::tools {

namespace {

namespace fs = std::filesystem;
namespace ws = drivers::stream;
using core::formats::CloudFormat;

struct RecordArgs {
  StreamTarget target;
  double duration_s = 0;
  std::uint64_t scans = 0;
  std::string out;
  bool json = false;
};

std::optional<CloudFormat> format_of(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".ply") return CloudFormat::kPly;
  if (ext == ".pcd") return CloudFormat::kPcd;
  if (ext == ".csv") return CloudFormat::kCsv;
  if (ext == ".3d") return CloudFormat::k3dtk;
  return std::nullopt;
}

// One file at `out`; for 3DTK the scans as DIR/scan000.3d, scan001.3d, ... (DIR: `out` without
// its extension), numbered from 0 as 3DTK's tools want them.
core::Expected<std::vector<std::string>> write_clouds(const std::vector<core::Cloud>& clouds,
                                                      CloudFormat format, const fs::path& out) {
  if (format != CloudFormat::k3dtk) {
    return drivers::write_cloud(clouds.at(0), format, out.parent_path().string(),
                                out.stem().string());
  }
  const fs::path dir = out.parent_path() / out.stem();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    return core::make_error(core::ErrorCode::kIo,
                            "cannot create " + dir.string() + ": " + ec.message());
  std::vector<std::string> files;
  for (std::size_t i = 0; i < clouds.size(); ++i) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "scan%03zu", i);
    auto written = drivers::write_cloud(clouds[i], format, dir.string(), stem);
    if (!written) return tl::unexpected(written.error());
    files.insert(files.end(), written->begin(), written->end());
  }
  return files;
}

std::string progress_text(const ws::RecorderCounts& r, const ws::MeterCounts& m, double s) {
  char text[160];
  std::snprintf(
      text, sizeof text, "record: %llu points, %llu scans, %.0f points/s, %llu gaps",
      static_cast<unsigned long long>(r.points), static_cast<unsigned long long>(r.complete_scans),
      s > 0 ? static_cast<double>(m.points) / s : 0.0, static_cast<unsigned long long>(m.gaps()));
  return text;
}

// How the recording ended: a failure (exit 1), the server stopping (fine), or neither.
struct Ending {
  std::string failure, stopped;
  double seconds = 0;
};

// Hands every message to the meter and the recorder until the deadline, the last scan, a signal
// or the stream's end.
Ending receive(ws::StreamClient& client, ws::StreamRecorder& recorder, ws::StreamMeter& meter,
               double duration_s) {
  Ending e;
  catch_stop_signals();
  const core::MonoTime start = drivers::mono_now();
  const core::MonoTime deadline =
      duration_s > 0 ? start + seconds(duration_s) : core::MonoTime::max();
  ProgressLine progress(start);
  for (core::MonoTime now = start; now < deadline && !recorder.done() && !stop_requested();
       now = drivers::mono_now()) {
    auto m = client.next(std::min(std::chrono::milliseconds(100),
                                  std::chrono::ceil<std::chrono::milliseconds>(deadline - now)));
    if (!m) {
      e.failure = m.error().message;
      break;
    }
    if (*m) {
      meter.add(**m, drivers::mono_now());
      recorder.add(**m);
      if (const auto* error = std::get_if<ws::ErrorMsg>(&(*m)->message)) {
        // A server that stops ends the recording; any other error message is a failure.
        (error->code == ws::ErrorCode::kShuttingDown ? e.stopped : e.failure) =
            "the server closed the stream: " + std::string(error->text);
        break;
      }
    }
    if (progress.due(now)) {
      progress.show(
          now, progress_text(recorder.counts(), meter.counts(), core::to_seconds(now - start)));
    }
  }
  progress.end();
  e.seconds = core::to_seconds(drivers::mono_now() - start);
  return e;
}

void print_summary(const RecordArgs& a, const std::string& server, ws::Frame frame,
                   const ws::RecorderCounts& r, const ws::MeterCounts& c, double seconds,
                   const std::vector<std::string>& files) {
  if (a.json) {
    const nlohmann::ordered_json j = {{"server", server},
                                      {"frame", std::string(ws::to_string(frame))},
                                      {"points", r.points},
                                      {"skipped_points", r.skipped_points},
                                      {"scans", r.complete_scans},
                                      {"incomplete_scans", r.incomplete_scans},
                                      {"scans_with_gaps", r.scans_with_gaps},
                                      {"blocks", c.blocks},
                                      {"gaps", c.gaps()},
                                      {"missed", c.all_missed()},
                                      {"seconds", seconds},
                                      {"interrupted", stop_requested()},
                                      {"files", files}};
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("server: %s\nframe: %s\n", server.c_str(), std::string(ws::to_string(frame)).c_str());
  for (const auto& [key, value] : {std::pair{"points", r.points},
                                   {"skipped_points", r.skipped_points},
                                   {"scans", r.complete_scans},
                                   {"incomplete_scans", r.incomplete_scans},
                                   {"scans_with_gaps", r.scans_with_gaps},
                                   {"blocks", c.blocks},
                                   {"gaps", c.gaps()},
                                   {"missed", c.all_missed()}}) {
    std::printf("%s: %llu\n", key, static_cast<unsigned long long>(value));
  }
  std::printf("seconds: %.3f\n", seconds);
  for (const auto& f : files) std::printf("file: %s\n", f.c_str());
}

int run_record(const RecordArgs& a) {
  const auto format = format_of(a.out);
  if (!format) {
    std::fprintf(stderr,
                 "yawscanctl record: --out %s: the extension must be .ply, .pcd, .csv or .3d\n",
                 a.out.c_str());
    return kUsage;
  }
  auto options = stream_client_options(a.target);
  if (!options) {
    std::fprintf(stderr, "yawscanctl record: --stream: %s\n", options.error().message.c_str());
    return kUsage;
  }
  const std::string server = options->server.to_string();
  auto client = ws::StreamClient::connect(*options);
  if (!client) {
    std::fprintf(stderr, "yawscanctl record: %s\n", client.error().message.c_str());
    return kFailure;
  }
  auto description = ws::parse_description(client->description());
  if (!description) {
    std::fprintf(stderr, "yawscanctl record: %s: %s\n", server.c_str(),
                 description.error().message.c_str());
    return kFailure;
  }
  ws::RecorderConfig rc;
  rc.frame = options->subscribe.frame;
  rc.description = *description;
  rc.scans = a.scans;
  rc.split = *format == CloudFormat::k3dtk;
  ws::StreamRecorder recorder(rc);
  ws::StreamMeter meter;
  const Ending ending = receive(*client, recorder, meter, a.duration_s);

  std::vector<std::string> files;
  if (const auto clouds = recorder.finish(); !clouds.empty()) {
    auto written = write_clouds(clouds, *format, fs::path(a.out));
    if (!written) {
      std::fprintf(stderr, "yawscanctl record: %s\n", written.error().message.c_str());
      return kFailure;
    }
    files = std::move(*written);
  }
  const ws::MeterCounts& c = meter.counts();
  print_summary(a, server, rc.frame, recorder.counts(), c, ending.seconds, files);
  if (!ending.failure.empty()) {
    std::fprintf(stderr, "yawscanctl record: %s (what arrived before is written)\n",
                 ending.failure.c_str());
    return kFailure;
  }
  if (!ending.stopped.empty())
    std::fprintf(stderr, "yawscanctl record: %s\n", ending.stopped.c_str());
  if (c.gaps() > 0) {
    std::fprintf(stderr,
                 "yawscanctl record: warning: %llu gaps, %llu blocks missed (the client did not "
                 "keep up, or the server dropped them)\n",
                 static_cast<unsigned long long>(c.gaps()),
                 static_cast<unsigned long long>(c.all_missed()));
  }
  return kOk;
}

}  // namespace

void add_record_command(CLI::App& app, Action& action) {
  static RecordArgs args;
  CLI::App* c = app.add_subcommand(
      "record", "record the daemon's live point stream into a cloud file (.ply .pcd .csv .3d)");
  add_stream_target_options(c, args.target);
  auto* duration =
      c->add_option("--duration", args.duration_s, "seconds to record")->check(CLI::PositiveNumber);
  c->add_option("--scans", args.scans,
                "record this many complete scans (from the next scan start), then stop")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1000000}))
      ->excludes(duration);
  c->add_option("--out", args.out,
                "FILE.ply, FILE.pcd, FILE.csv (all points), or DIR.3d (DIR/scanNNN.3d + .pose "
                "per complete scan)")
      ->required();
  c->add_flag("--json", args.json, "one JSON object instead of key: value lines");
  c->footer("Without --duration or --scans it records until SIGINT (Ctrl-C) or SIGTERM.");
  c->callback([&action] { action = [] { return run_record(args); }; });
}

}  // namespace yawscan::tools
