// Daemon (see header).
#include "yawscan/daemon/daemon.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <spdlog/spdlog.h>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <ctime>
#include <thread>

#include "yawscan/config/loader.hpp"
#include "yawscan/daemon/control_protocol.hpp"
#include "yawscan/daemon/control_requests.hpp"
#include "yawscan/daemon/logging.hpp"
#include "yawscan/daemon/rt/clock.hpp"
#include "yawscan/daemon/scanner_setup.hpp"

#ifndef YAWSCAN_VERSION
#define YAWSCAN_VERSION "0.0.0"
#endif

namespace yawscan::daemon {

using namespace std::chrono_literals;

const char* version() { return YAWSCAN_VERSION; }

namespace {

// The threads of the pipeline, in the order they start.
std::vector<std::pair<std::string, const config::ThreadSpec*>> thread_list(
    const config::ThreadsConfig& t) {
  return {{"lms_rx", &t.lms_rx},
          {"can_rx", &t.can_rx},
          {"gpio_rx", &t.gpio_rx},
          {"assembler", &t.assembler}};
}

// A session's directory name: the local start time, e.g. 20261214-061502.
std::string session_name() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

// Sections whose change needs the pipeline restarted on reload.
std::string pipeline_fingerprint(const config::YawscanConfig& c) {
  config::YawscanConfig only;
  only.threads = c.threads;
  only.memory = c.memory;
  only.lms = c.lms;
  only.can = c.can;
  only.scan_drive = c.scan_drive;
  only.base = c.base;
  only.servo = c.servo;
  only.gpio = c.gpio;
  only.scanner = c.scanner;
  only.clouds = c.clouds;
  only.recording = c.recording;
  only.log.rt_ring_capacity = c.log.rt_ring_capacity;
  return config::to_yaml(only);
}

std::string daemon_fingerprint(const config::YawscanConfig& c) {
  config::YawscanConfig only;
  only.daemon = c.daemon;
  only.stream = c.stream;
  return config::to_yaml(only);
}

nlohmann::json ring_json(const std::string& name, const RingCounters& c) {
  return {{"name", name},
          {"capacity", c.capacity},
          {"size", c.size},
          {"pushed", c.pushed},
          {"dropped", c.dropped},
          {"popped", c.popped},
          {"full_policy", "drop-newest"}};
}

double seconds_since(core::MonoTime then, core::MonoTime now) {
  return core::to_seconds(now - then);
}

}  // namespace

Daemon::Daemon(std::string config_path, config::YawscanConfig config)
    : config_path_(std::move(config_path)),
      config_(std::move(config)),
      drain_(std::chrono::milliseconds(config_.log.drain_period_ms)),
      monitor_(std::chrono::milliseconds(config_.supervisor.stall_timeout_ms)) {}

Daemon::~Daemon() {
  if (signal_fd_ >= 0) ::close(signal_fd_);
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

bool Daemon::start() {
  started_ = mono_now();
  memory_ = setup_memory(config_.memory);
  if (config_.memory.lock && !memory_.locked) {
    spdlog::warn("memory locking refused ({}); running on with pageable memory",
                 memory_.lock_error);
  }
  drain_.start();
  if (config_.stream.enabled) {
    auto server = StreamServer::open(config_.stream, stream_description(config_));
    if (server) {
      streamer_ = std::move(*server);
      streamer_->start();
      spdlog::info("stream: {}", streamer_->endpoint().to_string());
    } else {  // the robot still scans: the stream is an output among others
      stream_error_ = server.error().message;
      spdlog::error("stream: {}; running on without the point stream", stream_error_);
    }
  }
  if (config_.map2d.enabled) {
    mapper_ = std::make_unique<Mapper>(config_);
    mapper_->start();
    spdlog::info("map2d: {} virtual scans, map in {}",
                 config::name_of(config::kVirtualScanNames, config_.map2d.virtual_scan),
                 config_.map2d.out_dir.empty() ? "memory only" : config_.map2d.out_dir);
  }
  start_pipeline();

  ControlServer::Options opts{config_.daemon.control_socket,
                              config::parse_file_mode(config_.daemon.control_socket_mode),
                              config_.daemon.control_socket_group, 16};
  auto server = ControlServer::open(opts, [this](const nlohmann::json& r) { return handle(r); });
  if (!server) {
    spdlog::error("control socket: {}", server.error().message);
    return false;
  }
  control_ = std::move(*server);
  control_->start();
  spdlog::info("control: {}", control_->path());
  return true;
}

void Daemon::Devices::stop() {
  if (lms) lms->stop();      // takes the port from lms_rx, stops the stream, unit back to 9600
  if (servo) servo->stop();  // set point 0, power stage off
  if (can) can->stop();      // a last zero velocity command: the base brakes now
  if (gpio) gpio->stop();    // outputs off
}

void Daemon::Devices::finish() {
  if (assembler) {
    RtLog log(64);  // the thread has stopped: what it would still log is not worth a drain
    assembler->finish(mono_now(), log);
  }
  if (writer) writer->stop();      // writes the queued clouds
  if (recorder) recorder->stop();  // the file complete under its final name
}

void Daemon::start_pipeline() {
  // `scan stop|start` wait until the new devices are in: they start as last asked for.
  std::lock_guard scan_lock(scan_mutex_);
  const bool paused = scan_paused_.load();
  std::vector<std::unique_ptr<RtThread>> threads;
  std::size_t refused = 0, started = 0;
  std::string sched_error, affinity_error;
  // What a hard-timed thread touches of its stack: never past it (64 KiB left for the rest).
  const auto stack = static_cast<std::size_t>(std::min(config_.memory.prefault_stack_kib,
                                                       config_.memory.thread_stack_kib - 64)) *
                     1024;
  Devices d;
  d.lines_ready = std::make_unique<Doorbell>();
  if (config_.lms.enabled) {
    d.lms = std::make_unique<LmsLink>(config_.lms);
    d.lms->set_doorbell(d.lines_ready.get());
  }
  if (config_.can.enabled) {
    d.can = std::make_unique<CanLink>(config_.can, config_.scan_drive, config_.base);
  }
  if (config_.gpio.enabled) d.gpio = std::make_unique<GpioLink>(config_.gpio);
  if (config_.servo.enabled) {
    config::ServoConfig servo = config_.servo;
    servo.speed_deg_s = paused ? 0.0 : scanning_speed_deg_s(config_);
    d.servo = std::make_unique<ServoLink>(servo);
  }
  const config::CloudsConfig& cc = config_.clouds;
  d.clouds = std::make_unique<CloudPool>(static_cast<std::size_t>(cc.pool),
                                         static_cast<std::size_t>(cc.max_points),
                                         static_cast<std::size_t>(cc.max_lines));
  d.writer = std::make_unique<CloudWriter>(cc, *d.clouds);
  if (config_.recording.enabled) {
    auto recorder =
        SessionRecorder::open(config_.recording, session_name(), config::to_yaml(config_));
    if (recorder) {
      d.recorder = std::move(*recorder);
      spdlog::info("recording: {}", d.recorder->path());
    } else {
      spdlog::error("recording: {}; running on without it", recorder.error().message);
    }
  }
  d.assembler = std::make_unique<Assembler>(
      config_, inputs_of(d.lms.get(), d.can.get(), d.gpio.get()),
      AssemblerOutputs{d.clouds.get(), streamer_ ? &streamer_->ring() : nullptr,
                       streamer_ ? &streamer_->bell() : nullptr, d.recorder.get()});
  d.assembler->set_paused(paused);
  if (mapper_) d.writer->set_observer([m = mapper_.get()](const core::Cloud& c) { m->take(c); });
  d.writer->start();
  if (d.recorder) d.recorder->start();
  for (const auto& [name, spec] : thread_list(config_.threads)) {
    if (!spec->enabled) continue;
    RtThread::Step step;
    if (name == "lms_rx" && d.lms) {
      step = [link = d.lms.get()](core::MonoTime now, RtLog& log) { link->rx_step(now, log); };
    } else if (name == "can_rx" && d.can) {
      step = [link = d.can.get()](core::MonoTime now, RtLog& log) { link->rx_step(now, log); };
    } else if (name == "gpio_rx" && d.gpio) {
      step = [link = d.gpio.get()](core::MonoTime now, RtLog& log) { link->rx_step(now, log); };
    } else if (name == "assembler") {
      step = [a = d.assembler.get()](core::MonoTime now, RtLog& log) {
        a->step(now, log, &drivers::mono_now);
      };
    }
    // The assembler wakes when a line arrives, not only on its period.
    Doorbell* bell = name == "assembler" ? d.lines_ready.get() : nullptr;
    auto t = std::make_unique<RtThread>(name, *spec,
                                        static_cast<std::size_t>(config_.log.rt_ring_capacity),
                                        stack, std::move(step), bell);
    drain_.add(name, &t->log());
    const ThreadSetupResult r = t->start();
    ++started;
    if (!r.sched_error.empty()) {
      ++refused;
      sched_error = r.sched_error;
    }
    if (!r.affinity_error.empty()) affinity_error = name + ": " + r.affinity_error;
    threads.push_back(std::move(t));
  }
  if (refused > 0 && !rt_warned_) {
    spdlog::warn(
        "real-time scheduling refused for {} of {} threads ({}); running on with normal scheduling",
        refused, started, sched_error);
    rt_warned_ = true;
  }
  if (!affinity_error.empty() && !affinity_warned_) {
    spdlog::warn("CPU affinity not applied ({}); the thread runs on any CPU", affinity_error);
    affinity_warned_ = true;
  }
  spdlog::info("pipeline: {} threads started", started);
  if (d.lms) {
    d.lms->start();
    spdlog::info("lms: {} at {} baud", config_.lms.device, config_.lms.baud);
  }
  if (d.can) d.can->start();
  if (d.gpio) {
    d.gpio->start();
    // The drive-enable line follows the servo's wanted state (remembered until the chip is up).
    if (d.servo && config_.servo.enable_on_start) (void)d.gpio->set_enable(true);
  }
  if (d.servo) d.servo->start();
  std::unique_lock devices_lock(devices_mutex_);
  std::lock_guard lock(state_mutex_);
  threads_ = std::move(threads);
  devices_ = std::move(d);
  lamp_set_ = false;  // a new chip: drive the lamp again
  monitor_.reset();
}

bool Daemon::stop_pipeline(std::chrono::milliseconds timeout, std::atomic<const char*>* stage) {
  std::vector<std::unique_ptr<RtThread>> threads;
  Devices d;
  {
    std::unique_lock devices_lock(devices_mutex_);
    std::lock_guard lock(state_mutex_);
    threads.swap(threads_);
    std::swap(d, devices_);
  }
  if (stage) *stage = "devices";
  d.stop();
  if (stage) *stage = "hard-timed threads";
  for (auto& t : threads) t->request_stop();
  const core::MonoTime deadline = mono_now() + timeout;
  bool all = true;
  for (auto& t : threads) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - mono_now());
    if (t->join_for(std::max(left, 0ms))) {
      drain_.remove(&t->log());
    } else {
      spdlog::error("thread {} did not stop within {} ms", t->name(), timeout.count());
      all = false;
      (void)t.release();  // detached and still running: it must keep its object
    }
  }
  if (!all) {  // a detached thread may still call into its device or the assembler
    (void)d.lms.release();
    (void)d.can.release();
    (void)d.gpio.release();
    (void)d.assembler.release();
    (void)d.lines_ready.release();
    (void)d.clouds.release();
    (void)d.recorder.release();
    (void)d.writer.release();
    return all;
  }
  if (stage) *stage = "clouds and recording";
  d.finish();
  return all;
}

nlohmann::json Daemon::reload(const char* cause) {
  notifier_.reloading();
  spdlog::info("{}: reloading {}", cause, config_path_);
  auto loaded = config::load_config_file(config_path_);
  const core::MonoTime now = mono_now();
  if (!loaded) {
    for (const auto& d : loaded.error()) spdlog::error("{}", d.to_string());
    spdlog::error("reload refused: keeping the running configuration");
    std::lock_guard lock(state_mutex_);
    reload_ = ReloadInfo{false, config::to_string(loaded.error()), now};
    notifier_.ready("running; last reload refused (invalid configuration)");
    return config_refusal("reload of " + config_path_, loaded.error());
  }
  const Applied a = apply_config(std::move(*loaded), nullptr, "reload");
  nlohmann::json reply = {{"ok", true},
                          {"file", config_path_},
                          {"generation", a.generation},
                          {"restarted", a.restarted}};
  if (a.next_start) {
    reply["warning"] =
        "the daemon and stream sections changed in the file: they take effect at the next start";
  }
  return reply;
}

Daemon::Applied Daemon::apply_config(config::YawscanConfig next,
                                     const std::vector<std::string>* assignments,
                                     const std::string& what) {
  Applied a;
  a.restarted = pipeline_fingerprint(next) != pipeline_fingerprint(config_);
  a.next_start = daemon_fingerprint(next) != daemon_fingerprint(config_);
  if (a.next_start) {
    spdlog::warn("{}: changes in the daemon and stream sections take effect at the next start",
                 what);
  }
  set_log_level(next.log.level);
  if (a.restarted) {
    spdlog::info("{}: pipeline configuration changed, restarting the pipeline", what);
    stop_pipeline(std::chrono::milliseconds(config_.daemon.stop_timeout_ms));
  }
  {
    std::lock_guard lock(state_mutex_);
    const config::DaemonConfig kept = config_.daemon;
    const config::StreamConfig kept_stream = config_.stream;
    config_ = std::move(next);
    config_.daemon = kept;
    config_.stream = kept_stream;
    monitor_ = HeartbeatMonitor(std::chrono::milliseconds(config_.supervisor.stall_timeout_ms));
  }
  if (a.restarted) {
    MemorySetupResult memory = setup_memory(config_.memory);
    {
      std::lock_guard lock(state_mutex_);
      memory_ = std::move(memory);
    }
    start_pipeline();
    if (streamer_) streamer_->set_description(stream_description(config_));
  }
  {
    // Only now is the change complete: status never shows the new generation half applied.
    std::lock_guard lock(state_mutex_);
    a.generation = ++generation_;
    if (assignments == nullptr) {
      reload_ = ReloadInfo{true, "", mono_now()};
      unsaved_.clear();
    } else {
      for (const std::string& key : *assignments) unsaved_.push_back(key);
    }
  }
  spdlog::info("{}: configuration generation {} in force", what, a.generation);
  notifier_.ready("running");
  return a;
}

void Daemon::supervise(core::MonoTime now) {
  std::vector<std::uint64_t> beats;
  std::vector<std::string> names;
  {
    std::lock_guard lock(state_mutex_);
    for (const auto& t : threads_) {
      beats.push_back(t->counters().cycles.load(std::memory_order_relaxed));
      names.push_back(t->name());
    }
  }
  const auto verdict = monitor_.check(now, beats);
  for (std::size_t i : verdict.newly_stalled) {
    spdlog::error("thread {} stalled: no heartbeat for {} ms; the watchdog is no longer fed",
                  names[i], config_.supervisor.stall_timeout_ms);
  }
  for (std::size_t i : verdict.recovered) spdlog::warn("thread {} is beating again", names[i]);
  {
    std::lock_guard lock(state_mutex_);
    stalled_.clear();
    for (std::size_t i : verdict.stalled) stalled_.push_back(names[i]);
  }
  if (!lamp_set_ || lamp_on_ != verdict.all_alive) {  // the status lamp: every thread beating
    std::shared_lock lock(devices_mutex_);
    if (devices_.gpio && devices_.gpio->set_lamp(verdict.all_alive)) {
      lamp_set_ = true;
      lamp_on_ = verdict.all_alive;
    }
  }
  if (auto interval = notifier_.watchdog_interval();
      interval && verdict.all_alive && now >= next_watchdog_) {
    notifier_.watchdog();
    next_watchdog_ = now + *interval / 2;
  }
}

int Daemon::run() {
  sigset_t signals;
  sigemptyset(&signals);
  for (int s : {SIGTERM, SIGINT, SIGHUP}) sigaddset(&signals, s);
  // Blocked before any thread exists, so only the signalfd below ever sees them.
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal_fd_ = ::signalfd(-1, &signals, SFD_CLOEXEC);
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (signal_fd_ < 0 || wake_fd_ < 0) {
    spdlog::critical("{}: {}", signal_fd_ < 0 ? "signalfd" : "eventfd", std::strerror(errno));
    return 1;
  }
  if (!start()) {
    stop_pipeline(std::chrono::milliseconds(config_.daemon.stop_timeout_ms));
    drain_.stop();
    return 1;
  }
  notifier_.ready("running");
  spdlog::info("yawscand {} ready (pid {})", version(), ::getpid());

  std::chrono::milliseconds tick(config_.supervisor.check_period_ms);
  if (auto interval = notifier_.watchdog_interval()) {
    tick = std::min(tick, std::chrono::duration_cast<std::chrono::milliseconds>(*interval / 4));
    spdlog::info("systemd watchdog: every {} ms",
                 std::chrono::duration_cast<std::chrono::milliseconds>(*interval).count());
  }
  bool stopping = false;
  while (!stopping) {
    pollfd p[2] = {{signal_fd_, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
    const int rc = ::poll(p, 2, static_cast<int>(std::max<long>(tick.count(), 1)));
    if (rc > 0 && (p[0].revents & POLLIN) != 0) {
      signalfd_siginfo info{};
      if (::read(signal_fd_, &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
        if (info.ssi_signo == SIGHUP) {
          reload("SIGHUP");
          tick = std::min(tick, std::chrono::milliseconds(config_.supervisor.check_period_ms));
        } else {
          spdlog::info("{}: stopping", info.ssi_signo == SIGTERM ? "SIGTERM" : "SIGINT");
          stopping = true;
        }
      }
    }
    if (!stopping && rc > 0 && (p[1].revents & POLLIN) != 0) {
      std::uint64_t n = 0;
      [[maybe_unused]] const ssize_t r = ::read(wake_fd_, &n, sizeof n);
      run_config_changes();  // `config set`, `config reload`, `scan pattern`
      tick = std::min(tick, std::chrono::milliseconds(config_.supervisor.check_period_ms));
    }
    supervise(mono_now());
  }
  close_config_changes();  // a control request still waiting is told the daemon stops

  // A shutdown that hangs anyway (a driver call that does not return) must not keep the process:
  // after twice the stop timeout (at least 2 s) it names the stage on stderr and exits 1.
  std::atomic<const char*> stage{"notify"};
  std::mutex done_mutex;
  std::condition_variable done_cv;
  bool done = false;
  const auto grace = std::max(std::chrono::milliseconds(2000),
                              2 * std::chrono::milliseconds(config_.daemon.stop_timeout_ms));
  std::thread guard([&] {
    std::unique_lock lock(done_mutex);
    if (done_cv.wait_for(lock, grace, [&] { return done; })) return;
    const std::string msg = std::string("yawscand: shutdown stuck in stage '") + stage.load() +
                            "' for " + std::to_string(grace.count()) + " ms; exiting\n";
    [[maybe_unused]] const ssize_t n = ::write(2, msg.data(), msg.size());
    ::_exit(1);
  });
  notifier_.stopping();
  const core::MonoTime stop_started = mono_now();
  stage = "control socket";
  if (control_) control_->stop();
  stage = "pipeline";
  const bool clean =
      stop_pipeline(std::chrono::milliseconds(config_.daemon.stop_timeout_ms), &stage);
  stage = "2D map";
  if (mapper_) mapper_->stop();  // the last scans integrated, the map files written
  stage = "point stream";
  if (streamer_) streamer_->stop();
  stage = "log drain";
  drain_.stop();
  control_.reset();
  {
    std::lock_guard lock(done_mutex);
    done = true;
  }
  done_cv.notify_all();
  guard.join();
  spdlog::info("stopped in {:.0f} ms{}", 1000.0 * seconds_since(stop_started, mono_now()),
               clean ? "" : " (not clean: a thread did not stop)");
  return clean ? 0 : 1;
}

nlohmann::json Daemon::handle(const nlohmann::json& request) {
  static const char* const kCommands[] = {"status", "version", "reload", "drive",   "base",
                                          "scan",   "save",    "config", "counters"};
  const std::string cmd = request.at("cmd").get<std::string>();
  if (cmd == "status") return status_json();
  if (cmd == "version") {
    return {{"ok", true},
            {"version", version()},
            {"protocol", kControlProtocolVersion},
            {"commands", kCommands}};
  }
  if (cmd == "reload") {
    ::kill(::getpid(), SIGHUP);  // the main loop reloads, exactly as for a SIGHUP
    return {{"ok", true}, {"reload", "requested"}};
  }
  if (cmd == "drive") return drive_command(request);
  if (cmd == "base") {
    std::shared_lock lock(devices_mutex_);
    if (!devices_.can) return control_error("the CAN bus is disabled (can.enabled: false)");
    return devices_.can->handle(request);
  }
  if (cmd == "scan") return scan_command(request);
  if (cmd == "save") return save_command(request);
  if (cmd == "config") return config_command(request);
  if (cmd == "counters") return counters_command(request);
  std::string known;
  for (const char* c : kCommands) known += (known.empty() ? "" : ", ") + std::string(c);
  return control_error("unknown command '" + cmd + "' (known: " + known + ")");
}

nlohmann::json Daemon::drive_command(const nlohmann::json& request) {
  std::shared_lock lock(devices_mutex_);
  if (!devices_.servo)
    return control_error("the servo amplifier is disabled (servo.enabled: false)");
  nlohmann::json reply = devices_.servo->handle(request);
  const std::string action = request.value("action", "status");
  if (devices_.gpio && reply.value("ok", false) && (action == "enable" || action == "disable")) {
    // The drive-enable line goes with the amplifier's power stage.
    if (auto ok = devices_.gpio->set_enable(action == "enable"); !ok) {
      reply["enable_line"] = ok.error().message;
    }
  }
  return reply;
}

nlohmann::json Daemon::status_json() {
  const core::MonoTime now = mono_now();
  std::lock_guard lock(state_mutex_);
  nlohmann::json threads = nlohmann::json::array();
  nlohmann::json rings = nlohmann::json::array();
  std::uint64_t log_dropped = 0;
  for (const auto& t : threads_) {
    const LoopCounters& c = t->counters();
    const auto cycles = c.cycles.load(std::memory_order_relaxed);
    const auto sum = c.sum_latency_ns.load(std::memory_order_relaxed);
    const RingCounters log = t->log().ring().counters();
    log_dropped += log.dropped;
    threads.push_back({
        {"name", t->name()},
        {"running", t->running()},
        {"policy", t->setup().realtime ? "fifo" : "other"},
        {"priority", t->setup().realtime ? t->spec().priority : 0},
        {"cpus", t->spec().cpus},
        {"pinned", t->setup().pinned},
        {"period_us", t->spec().period_us},
        {"heartbeat", cycles},
        {"cycles", cycles},
        {"overruns", c.overruns.load(std::memory_order_relaxed)},
        {"rung", c.rung.load(std::memory_order_relaxed)},
        {"missed_deadlines", c.missed.load(std::memory_order_relaxed)},
        {"latency_us",
         {{"last", static_cast<double>(c.last_latency_ns.load(std::memory_order_relaxed)) / 1e3},
          {"avg", cycles ? static_cast<double>(sum) / 1e3 / static_cast<double>(cycles) : 0.0},
          {"max", static_cast<double>(c.max_latency_ns.load(std::memory_order_relaxed)) / 1e3}}},
        {"stalled", std::find(stalled_.begin(), stalled_.end(), t->name()) != stalled_.end()},
    });
    rings.push_back(ring_json(t->name() + ".log", log));
  }
  nlohmann::json devices = nlohmann::json::object();
  if (devices_.lms) {
    devices["lms"] = devices_.lms->status();
    rings.push_back(ring_json("lms_rx.scans", devices_.lms->ring().counters()));
  }
  if (devices_.can) {
    CanLink& c = *devices_.can;
    devices["can"] = c.status();
    rings.push_back(ring_json("can_rx.drive", c.drive_ring().counters()));
    rings.push_back(ring_json("can_rx.wheels", c.wheel_ring().counters()));
    rings.push_back(ring_json("can_rx.gyro", c.gyro_ring().counters()));
    rings.push_back(ring_json("can_rx.incline", c.incline_ring().counters()));
    rings.push_back(ring_json("can_rx.sonar", c.sonar_ring().counters()));
  }
  if (devices_.gpio) {
    devices["gpio"] = devices_.gpio->status();
    rings.push_back(ring_json("gpio_rx.index", devices_.gpio->ring().counters()));
  }
  if (devices_.servo) devices["servo"] = devices_.servo->status();
  nlohmann::json assembler = devices_.assembler ? devices_.assembler->status(now) : nullptr;
  nlohmann::json stream = nullptr;
  if (streamer_) {
    rings.push_back(ring_json("assembler.stream", streamer_->ring().counters()));
    stream = streamer_->status();
  } else if (!stream_error_.empty()) {
    stream = {{"error", stream_error_}};
  }
  if (devices_.clouds) {
    rings.push_back(ring_json("assembler.clouds", devices_.clouds->finished_counters()));
  }
  nlohmann::json clouds = devices_.writer ? devices_.writer->status() : nullptr;
  nlohmann::json recording = devices_.recorder ? devices_.recorder->status() : nullptr;
  nlohmann::json map2d = mapper_ ? mapper_->status() : nullptr;
  nlohmann::json watchdog = {{"enabled", notifier_.watchdog_interval().has_value()},
                             {"sent", notifier_.watchdog_sent()},
                             {"stalled", stalled_}};
  if (auto interval = notifier_.watchdog_interval()) watchdog["interval_us"] = interval->count();
  return {
      {"ok", true},
      {"version", version()},
      {"pid", ::getpid()},
      {"uptime_s", seconds_since(started_, now)},
      {"config",
       {{"file", config_path_},
        {"generation", generation_},
        {"unsaved", unsaved_},
        {"last_reload",
         {{"ok", reload_.ok},
          {"error", reload_.error},
          {"ago_s", reload_.at == core::MonoTime{}
                        ? nullptr
                        : nlohmann::json(seconds_since(reload_.at, now))}}}}},
      {"memory",
       {{"locked", memory_.locked},
        {"lock_error", memory_.lock_error},
        {"heap_prefaulted_mib", memory_.heap_prefaulted_bytes >> 20}}},
      {"watchdog", watchdog},
      {"threads", threads},
      {"devices", devices},
      {"assembler", assembler},
      {"clouds", clouds},
      {"recording", recording},
      {"stream", stream},
      {"map2d", map2d},
      {"rings", rings},
      {"log", {{"dropped", log_dropped}}},
  };
}

}  // namespace yawscan::daemon
