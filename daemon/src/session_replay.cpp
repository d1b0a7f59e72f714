// Session replay (see header).
#include "yawscan/daemon/session_replay.hpp"

#include <algorithm>
#include <filesystem>

#include "yawscan/config/loader.hpp"
#include "yawscan/daemon/assembler.hpp"
#include "yawscan/daemon/cloud_writer.hpp"
#include "yawscan/daemon/session_format.hpp"
#include "yawscan/daemon/stream_server.hpp"
#include "yawscan/drivers/clock.hpp"
#include "yawscan/drivers/file_io.hpp"

namespace yawscan::daemon {

namespace {

// Rings as large as one step can fill: the live rings' capacities bound what a step consumed.
struct ReplayRings {
  explicit ReplayRings(const config::YawscanConfig& c)
      : lines(static_cast<std::size_t>(c.lms.ring_capacity) + 8),
        drive(static_cast<std::size_t>(c.can.ring_capacity) + 8),
        index(static_cast<std::size_t>(c.gpio.ring_capacity) + 8),
        wheels(static_cast<std::size_t>(c.can.ring_capacity) + 8),
        gyro(static_cast<std::size_t>(c.can.ring_capacity) + 8),
        incline(static_cast<std::size_t>(c.can.ring_capacity) + 8) {}
  SpscRing<LmsLine> lines;
  SpscRing<DriveSample> drive;
  SpscRing<IndexEdge> index;
  SpscRing<WheelSample> wheels;
  SpscRing<GyroSample> gyro;
  SpscRing<InclineSample> incline;
};

// One pass over the session's records into a fresh assembler (and the stream, if any).
core::Expected<void> replay_once(SessionReader& reader, const config::YawscanConfig& config,
                                 const ReplayOptions& options, StreamServer* server,
                                 const std::string& file, ReplayResult& result,
                                 core::MonoTime& first, core::MonoTime& last) {
  ReplayRings rings(config);
  CloudPool pool(static_cast<std::size_t>(config.clouds.pool),
                 static_cast<std::size_t>(config.clouds.max_points),
                 static_cast<std::size_t>(config.clouds.max_lines));
  CloudWriter writer(config.clouds, pool);
  if (options.on_cloud) writer.set_observer(options.on_cloud);
  AssemblerInputs in{&rings.lines, &rings.drive,   &rings.index, &rings.wheels,
                     &rings.gyro,  &rings.incline, nullptr};
  SpscRing<StreamItem>* stream = server != nullptr ? &server->ring() : nullptr;
  Assembler assembler(
      config, in, AssemblerOutputs{&pool, stream, server != nullptr ? &server->bell() : nullptr});
  RtLog log(4096);
  core::MonoTime session_start{};
  const core::MonoTime pass_start = drivers::mono_now();
  SessionRecord record;
  for (;;) {
    auto more = reader.next(record);
    if (!more) return core::make_error(more.error().code, file + ": " + more.error().message);
    if (!*more) break;
    ++result.records;
    bool pushed = true;
    std::visit(
        [&](const auto& r) {
          using T = std::decay_t<decltype(r)>;
          if constexpr (std::is_same_v<T, DriveSample>) pushed = rings.drive.try_push(r);
          if constexpr (std::is_same_v<T, IndexEdge>) pushed = rings.index.try_push(r);
          if constexpr (std::is_same_v<T, WheelSample>) pushed = rings.wheels.try_push(r);
          if constexpr (std::is_same_v<T, GyroSample>) pushed = rings.gyro.try_push(r);
          if constexpr (std::is_same_v<T, InclineSample>) pushed = rings.incline.try_push(r);
          if constexpr (std::is_same_v<T, LmsLine>) {
            pushed = rings.lines.try_push(r);
            ++result.lines;
          }
          if constexpr (std::is_same_v<T, StepMark>) {
            if (result.steps++ == 0) first = r.now;
            if (session_start == core::MonoTime{}) session_start = r.now;
            last = r.now;
            if (options.speed > 0) {  // paced: the session's time, scaled
              drivers::sleep_until(pass_start + std::chrono::duration_cast<core::Nanos>(
                                                    (r.now - session_start) / options.speed));
            }
            // Backpressure instead of drops: the stream server empties the ring.
            if (server != nullptr) server->wait_for_room();
            assembler.step(r.now, log, nullptr);
            writer.drain();
            LogRecord discard;
            while (log.ring().try_pop(discard)) {
            }
          }
          if constexpr (std::is_same_v<T, LostMark>) result.lost += r.records;
        },
        record);
    if (!pushed) {
      return core::make_error(core::ErrorCode::kParse,
                              file + ": more inputs in one step than the daemon's rings hold");
    }
  }
  assembler.finish(last, log);
  writer.drain();
  const nlohmann::json s = assembler.status(last);
  result.points += s["scans"]["points"].get<std::uint64_t>();
  result.scans += s["scans"]["scans"].get<std::uint64_t>();
  const nlohmann::json w = writer.status();
  if (w["failed"].get<std::uint64_t>() > 0) {
    return core::make_error(core::ErrorCode::kIo, w["last_error"].get<std::string>());
  }
  return {};
}

// The stream server a replay serves on (options.serve), started, with its clients there.
core::Expected<std::unique_ptr<StreamServer>> serve_stream(const config::YawscanConfig& config,
                                                           const ReplayOptions& options) {
  if (options.serve.empty()) return std::unique_ptr<StreamServer>{};
  return serve_offline(config.stream, options.serve, stream_description(config),
                       options.wait_clients, options.wait_timeout, options.on_listening);
}

}  // namespace

core::Expected<ReplayResult> replay_session(const std::string& path, const ReplayOptions& options) {
  const std::string file = std::filesystem::is_directory(path) ? path + "/session.yss" : path;
  auto bytes = drivers::read_file(file);
  if (!bytes) return tl::unexpected(bytes.error());
  auto reader = SessionReader::open(*bytes);
  if (!reader) return core::make_error(reader.error().code, file + ": " + reader.error().message);
  std::string yaml = reader->config_yaml();
  if (!options.assignments.empty()) {
    auto edited =
        config::apply_assignments(yaml, file + " (its configuration)", options.assignments);
    if (!edited) {
      return core::make_error(core::ErrorCode::kInvalidArgument, config::to_string(edited.error()));
    }
    yaml = edited->text;
  }
  auto loaded = config::load_config_text(yaml, file + " (its configuration)");
  if (!loaded) {
    return core::make_error(core::ErrorCode::kParse, config::to_string(loaded.error()));
  }
  config::YawscanConfig config = *loaded;
  if (!options.out_dir.empty()) config.clouds.out_dir = options.out_dir;
  if (!options.formats.empty()) {
    config.clouds.formats.clear();
    for (const auto f : options.formats) {
      const auto name = std::string(core::formats::to_string(f));
      for (const auto& [n, v] : config::kCloudFormatNames) {
        if (n == name) config.clouds.formats.push_back(v);
      }
    }
  }
  if (!options.write_clouds) config.clouds.out_dir.clear();
  ReplayResult result;
  result.out_dir = config.clouds.out_dir;
  if (config.clouds.out_dir.empty() && options.serve.empty() && options.write_clouds) {
    return core::make_error(core::ErrorCode::kInvalidArgument,
                            "the recording wrote no clouds (clouds.out_dir was empty): give --out");
  }
  auto server = serve_stream(config, options);
  if (!server) return tl::unexpected(server.error());
  if (options.on_config) options.on_config(config);
  const core::MonoTime t0 = drivers::mono_now();
  core::MonoTime first{}, last{};
  for (int round = 0; round < std::max(options.repeat, 1); ++round) {
    auto again = SessionReader::open(*bytes);
    if (!again) return core::make_error(again.error().code, file + ": " + again.error().message);
    auto done = replay_once(*again, config, options, server->get(), file, result, first, last);
    if (!done) return tl::unexpected(done.error());
  }
  if (*server) {  // the clients get what is queued for them (up to 10 s), then a last word
    (*server)->finish(std::chrono::seconds(10));
    const nlohmann::json st = (*server)->status();
    result.stream = st["address"].get<std::string>();
    result.streamed_points = st["points_in"].get<std::uint64_t>();
    result.stream_dropped_blocks = st["dropped_blocks"].get<std::uint64_t>();
  }
  result.session_s = std::max(options.repeat, 1) * core::to_seconds(last - first);
  result.replay_s = core::to_seconds(drivers::mono_now() - t0);
  std::error_code ec;
  if (result.out_dir.empty()) return result;
  for (const auto& entry : std::filesystem::directory_iterator(result.out_dir, ec)) {
    if (entry.path().filename().string().rfind("scan", 0) == 0) {
      result.files.push_back(entry.path().string());
    }
  }
  std::sort(result.files.begin(), result.files.end());
  return result;
}

}  // namespace yawscan::daemon
