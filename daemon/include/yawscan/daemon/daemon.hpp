// yawscand's process: memory and real-time set-up, the pipeline threads, the log drain, the
// control socket (its commands: here and control_commands.cpp), signals (SIGTERM/SIGINT stop,
// SIGHUP reloads) and the systemd watchdog, fed only while every hard-timed thread's heartbeat
// advances.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "yawscan/config/sections.hpp"
#include "yawscan/daemon/assembler.hpp"
#include "yawscan/daemon/can_link.hpp"
#include "yawscan/daemon/cloud_writer.hpp"
#include "yawscan/daemon/control_server.hpp"
#include "yawscan/daemon/gpio_link.hpp"
#include "yawscan/daemon/heartbeat_monitor.hpp"
#include "yawscan/daemon/lms_link.hpp"
#include "yawscan/daemon/mapper.hpp"
#include "yawscan/daemon/notifier.hpp"
#include "yawscan/daemon/rt/log_drain.hpp"
#include "yawscan/daemon/rt/rt_thread.hpp"
#include "yawscan/daemon/servo_link.hpp"
#include "yawscan/daemon/session_recorder.hpp"
#include "yawscan/daemon/stream_server.hpp"

namespace yawscan::daemon {

const char* version();

class Daemon {
 public:
  Daemon(std::string config_path, config::YawscanConfig config);
  ~Daemon();

  // Runs until SIGTERM or SIGINT; returns the process exit code (0 on a clean stop).
  int run();

 private:
  struct ReloadInfo {
    bool ok = true;
    std::string error;
    core::MonoTime at{};
  };
  // What applying a configuration did.
  struct Applied {
    int generation = 0;
    bool restarted = false;   // the pipeline sections changed: it was restarted
    bool next_start = false;  // the daemon or stream section differed: kept until the next start
  };
  // A configuration change asked for on the control socket (`config set`, `config reload`,
  // `scan pattern`): run by the main loop, one at a time, exactly like SIGHUP's reload, so the
  // two never race; the control thread waits for the reply.
  struct ConfigChange {
    bool reload = false;                   // the file again; else `assignments` on the running one
    std::vector<std::string> assignments;  // key.path=value
    std::string what;                      // "config set", for messages
    bool started = false, done = false;    // changes_mutex_
    nlohmann::json reply;
  };

  bool start();
  void start_pipeline();
  bool stop_pipeline(std::chrono::milliseconds timeout, std::atomic<const char*>* stage = nullptr);
  nlohmann::json drive_command(const nlohmann::json& request);
  // Main loop: the file loaded and applied (SIGHUP, `config reload`); the reply of `config
  // reload`. `cause` names who asked, for the log.
  nlohmann::json reload(const char* cause);
  // Main loop: `next` becomes the running configuration (daemon and stream sections excepted),
  // the pipeline restarted when its sections changed. `assignments`: what `config set` changed
  // (kept in unsaved_); null: `next` is the file's (unsaved_ cleared, reload_ recorded).
  Applied apply_config(config::YawscanConfig next, const std::vector<std::string>* assignments,
                       const std::string& what);
  void supervise(core::MonoTime now);
  nlohmann::json handle(const nlohmann::json& request);
  nlohmann::json status_json();

  // The control commands (control_commands.cpp); each runs on the control thread.
  nlohmann::json scan_command(const nlohmann::json& request);
  nlohmann::json scan_state();
  nlohmann::json save_command(const nlohmann::json& request);
  nlohmann::json config_command(const nlohmann::json& request);
  nlohmann::json counters_command(const nlohmann::json& request);
  // Control thread: queues a change for the main loop, wakes it and waits for its reply.
  static ConfigChange config_change(bool reload, std::vector<std::string> assignments,
                                    std::string what);
  nlohmann::json change_config(ConfigChange change);
  // Main loop: runs the queued changes; close_config_changes() refuses them from now on.
  void run_config_changes();
  void close_config_changes();
  nlohmann::json assign_config(const std::vector<std::string>& assignments,
                               const std::string& what);

  std::string config_path_;
  config::YawscanConfig config_;
  std::mutex state_mutex_;  // config_, threads_, reload_, stalled_ vs. the control thread
  std::vector<std::unique_ptr<RtThread>> threads_;
  // The point stream (stream.enabled): it outlives the pipeline (clients stay connected across
  // reloads); the assembler of each pipeline pushes into its ring.
  std::unique_ptr<StreamServer> streamer_;
  std::string stream_error_;
  // The 2D line map (map2d.enabled): it outlives the pipeline too (a reload keeps the map).
  std::unique_ptr<Mapper> mapper_;
  // The devices and the assembler; they live as long as the pipeline's threads (start_pipeline).
  struct Devices {
    std::unique_ptr<Doorbell> lines_ready;  // lms_rx rings the assembler (outlives both)
    std::unique_ptr<LmsLink> lms;           // rx_step on lms_rx
    std::unique_ptr<CanLink> can;           // rx_step on can_rx
    std::unique_ptr<GpioLink> gpio;         // rx_step on gpio_rx
    std::unique_ptr<ServoLink> servo;       // its own poller thread
    // The assembler's outputs (declared first: they outlive it).
    std::unique_ptr<CloudPool> clouds;
    std::unique_ptr<SessionRecorder> recorder;  // recording.enabled
    std::unique_ptr<CloudWriter> writer;        // its own thread
    std::unique_ptr<Assembler> assembler;
    void stop();
    void finish();  // after the hard-timed threads stopped: the scan in progress, files closed
  };
  Devices devices_;
  // Held shared by control commands that talk to a device (they may wait on it), exclusively
  // while the pipeline swaps its devices: a reload never destroys a device in use.
  std::shared_mutex devices_mutex_;
  bool lamp_set_ = false;
  bool lamp_on_ = false;
  LogDrain drain_;
  std::unique_ptr<ControlServer> control_;
  Notifier notifier_;
  HeartbeatMonitor monitor_;
  MemorySetupResult memory_;
  core::MonoTime started_{};
  core::MonoTime next_watchdog_{};
  int generation_ = 1;
  ReloadInfo reload_;
  std::vector<std::string> unsaved_;  // `config set` assignments in force that the file lacks
  std::vector<std::string> stalled_;
  bool rt_warned_ = false;
  bool affinity_warned_ = false;
  int signal_fd_ = -1;
  // `scan stop` (true) / `scan start`: survives pipeline restarts. Written under scan_mutex_,
  // which start_pipeline() holds from building the devices to swapping them in, so a new
  // pipeline always starts in the state last asked for.
  std::mutex scan_mutex_;
  std::atomic<bool> scan_paused_{false};
  // Configuration changes from the control socket, for the main loop (ConfigChange).
  std::mutex changes_mutex_;
  std::condition_variable changes_cv_;
  std::deque<std::shared_ptr<ConfigChange>> changes_;
  bool changes_closed_ = false;  // the main loop has left: refused
  int wake_fd_ = -1;             // eventfd: a queued change wakes the main loop
};

}  // namespace yawscan::daemon
