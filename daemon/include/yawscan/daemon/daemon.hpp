// yawscand's process: memory and real-time set-up, the pipeline threads, the log drain, the
// control socket, signals (SIGTERM/SIGINT stop, SIGHUP reloads) and the systemd watchdog,
// fed only while every hard-timed thread's heartbeat advances.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "yawscan/config/sections.hpp"
#include "yawscan/daemon/control_server.hpp"
#include "yawscan/daemon/heartbeat_monitor.hpp"
#include "yawscan/daemon/lms_link.hpp"
#include "yawscan/daemon/notifier.hpp"
#include "yawscan/daemon/rt/log_drain.hpp"
#include "yawscan/daemon/rt/rt_thread.hpp"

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
  void reload();
  void supervise(core::MonoTime now);
  nlohmann::json handle(const nlohmann::json& request);
  nlohmann::json status_json();

  std::string config_path_;
  config::YawscanConfig config_;
  std::mutex state_mutex_;  // config_, threads_, reload_, stalled_ vs. the control thread
  std::vector<std::unique_ptr<RtThread>> threads_;
  std::unique_ptr<LmsLink> lms_;  // the scanner; its rx_step runs on lms_rx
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
