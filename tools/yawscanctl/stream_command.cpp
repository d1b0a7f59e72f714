// yawscanctl stream stats: subscribes to the daemon's point stream for a while and reports what
// this client saw: rates, gaps, scans, the latency from each telegram to its points arriving
// here (drivers/stream/stream_meter.hpp) and the server's last status message.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <string>

#include "commands.hpp"
#include "stream_common.hpp"
#include "yawscan/drivers/clock.hpp"
#include "yawscan/drivers/stream/stream_description.hpp"
#include "yawscan/drivers/stream/stream_meter.hpp"

namespace yawscan::tools {

namespace {

namespace ws = drivers::stream;

struct StatsArgs {
  StreamTarget target;
  double duration_s = 5.0;
  bool json = false;
};

double ms(core::Nanos d) { return std::chrono::duration<double, std::milli>(d).count(); }

// A value for a `key: value` line: strings bare, fractions with 3 decimals.
std::string text(const nlohmann::ordered_json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (!v.is_number_float()) return v.dump();
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v.get<double>());
  return b;
}

int run_stream_stats(const StatsArgs& a) {
  auto options = stream_client_options(a.target);
  if (!options) {
    std::fprintf(stderr, "yawscanctl stream stats: --stream: %s\n",
                 options.error().message.c_str());
    return kUsage;
  }
  auto client = ws::StreamClient::connect(*options);
  if (!client) {
    std::fprintf(stderr, "yawscanctl stream stats: %s\n", client.error().message.c_str());
    return kFailure;
  }
  const auto description = ws::parse_description(client->description());
  ws::StreamMeter meter;
  catch_stop_signals();
  const std::uint64_t bytes_at_start = client->bytes_received();
  const core::MonoTime start = drivers::mono_now();
  const core::MonoTime end = start + seconds(a.duration_s);
  ProgressLine progress(start);
  std::string failure;
  for (core::MonoTime now = start; now < end && !stop_requested(); now = drivers::mono_now()) {
    auto m = client->next(std::min(std::chrono::milliseconds(100),
                                   std::chrono::ceil<std::chrono::milliseconds>(end - now)));
    if (!m) {
      failure = m.error().message;
      break;
    }
    if (*m) meter.add(**m, drivers::mono_now());
    if (progress.due(now)) {
      char text[96];
      std::snprintf(text, sizeof text, "stream stats: %llu points, %llu gaps",
                    static_cast<unsigned long long>(meter.counts().points),
                    static_cast<unsigned long long>(meter.counts().gaps()));
      progress.show(now, text);
    }
  }
  progress.end();
  const double s = std::max(core::to_seconds(drivers::mono_now() - start), 1e-9);
  const ws::MeterCounts& c = meter.counts();
  const core::LatencySummary l = meter.latency();
  const double mb = static_cast<double>(client->bytes_received() - bytes_at_start) / 1e6;

  nlohmann::ordered_json j = {
      {"server", options->server.to_string()},
      {"daemon", description ? description->daemon : std::string()},
      {"frame", std::string(ws::to_string(options->subscribe.frame))},
      {"decimation", options->subscribe.decimation},
      {"seconds", s},
      {"messages", c.messages},
      {"blocks", c.blocks},
      {"points", c.points},
      {"points_per_s", static_cast<double>(c.points) / s},
      {"blocks_per_s", static_cast<double>(c.blocks) / s},
      {"mb_per_s", mb / s},
      {"scans", c.scan_ends},
      {"scan_starts", c.scan_starts},
      {"gaps", c.gaps()},
      {"missed", c.all_missed()},
      {"gap_messages", c.gap_messages},
      {"seq_jumps", c.seq_jumps},
      {"latency_blocks", l.count},
      {"latency_p50_ms", ms(l.p50)},
      {"latency_p99_ms", ms(l.p99)},
      {"latency_max_ms", ms(l.max)},
      {"latency_note",
       "telegram's last byte -> receipt here, CLOCK_MONOTONIC: meaningful only "
       "on the daemon's host"}};
  if (const auto& st = meter.last_status()) {
    j["status"] = {{"server_time_ns", st->server_time_ns},
                   {"points_in", st->points_in},
                   {"ring_dropped", st->ring_dropped},
                   {"sent", st->sent},
                   {"dropped", st->dropped},
                   {"queued", st->queued},
                   {"queue_capacity", st->queue_capacity},
                   {"clients", st->clients}};
  } else {
    j["status"] = nullptr;
  }
  if (a.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    for (const auto& [key, value] : j.items()) {
      if (key != "status") std::printf("%s: %s\n", key.c_str(), text(value).c_str());
    }
    if (j["status"].is_object()) {
      for (const auto& [key, value] : j["status"].items()) {
        std::printf("status_%s: %s\n", key.c_str(), text(value).c_str());
      }
    } else {
      std::printf("status: none received\n");
    }
  }
  if (!failure.empty()) {
    std::fprintf(stderr, "yawscanctl stream stats: %s\n", failure.c_str());
    return kFailure;
  }
  return kOk;
}

}  // namespace

void add_stream_commands(CLI::App& app, Action& action) {
  static StatsArgs args;
  CLI::App* stream = app.add_subcommand("stream", "the daemon's live point stream");
  stream->require_subcommand(1);
  CLI::App* c = stream->add_subcommand(
      "stats", "subscribe for a while and report rate, gaps and latency seen by this client");
  add_stream_target_options(c, args.target);
  c->add_option("--duration", args.duration_s, "seconds to measure")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  c->add_flag("--json", args.json, "one JSON object instead of key: value lines");
  c->callback([&action] { action = [] { return run_stream_stats(args); }; });
}

}  // namespace yawscan::tools
