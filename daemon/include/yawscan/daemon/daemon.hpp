// yawscand's process: memory and real-time set-up, the pipeline threads, the log drain, the
// control socket, signals (SIGTERM/SIGINT stop, SIGHUP reloads) and the systemd watchdog,
// fed only while every hard-timed thread's heartbeat advances.
#pragma once

#include <atomic>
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
#include "yawscan/daemon/notifier.hpp"
#include "yawscan/daemon/rt/log_drain.hpp"
#include "yawscan/daemon/rt/rt_thread.hpp"
#include "yawscan/daemon/servo_link.hpp"
#include "yawscan/daemon/session_recorder.hpp"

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

  bool start();
  void start_pipeline();
  bool stop_pipeline(std::chrono::milliseconds timeout, std::atomic<const char*>* stage = nullptr);
  nlohmann::json drive_command(const nlohmann::json& request);
  void reload();
  void supervise(core::MonoTime now);
  nlohmann::json handle(const nlohmann::json& request);
  nlohmann::json status_json();

  std::string config_path_;
  config::YawscanConfig config_;
  std::mutex state_mutex_;  // config_, threads_, reload_, stalled_ vs. the control thread
  std::vector<std::unique_ptr<RtThread>> threads_;
  // The devices and the assembler; they live as long as the pipeline's threads (start_pipeline).
  struct Devices {
    std::unique_ptr<Doorbell> lines_ready;  // lms_rx rings the assembler (outlives both)
    std::unique_ptr<LmsLink> lms;           // rx_step on lms_rx
    std::unique_ptr<CanLink> can;           // rx_step on can_rx
    std::unique_ptr<GpioLink> gpio;         // rx_step on gpio_rx
    std::unique_ptr<ServoLink> servo;       // its own poller thread
    // The assembler's outputs (declared first: they outlive it).
    std::unique_ptr<CloudPool> clouds;
    std::unique_ptr<SpscRing<StreamPoint>> stream;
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
  std::vector<std::string> stalled_;
  bool rt_warned_ = false;
  bool affinity_warned_ = false;
  int signal_fd_ = -1;
};

}  // namespace yawscan::daemon
