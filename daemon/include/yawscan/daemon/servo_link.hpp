// The daemon's link to the scanDrive servo amplifier over Modbus: a normal-priority poller thread
// (never a hard-timed one) that connects (retrying every servo.reconnect_ms), applies the
// wanted state (at first start: servo.enable_on_start and servo.speed_deg_s; after a reconnect:
// the last commanded state), polls the status block every servo.poll_ms and logs each change
// once. Control requests ({"cmd":"drive",...}) run under the client's mutex with a bounded wait.
// On stop the drive is left stopped: set point 0 and power stage disabled.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "yawscan/config/sections.hpp"
#include "yawscan/core/time.hpp"
#include "yawscan/drivers/modbus/modbus_client.hpp"

namespace yawscan::daemon {

// servo.* as the Modbus client's settings.
drivers::modbus::ModbusClientConfig modbus_client_config(const config::ServoConfig& config);

class ServoLink {
 public:
  explicit ServoLink(const config::ServoConfig& config);
  ~ServoLink();
  ServoLink(const ServoLink&) = delete;
  ServoLink& operator=(const ServoLink&) = delete;

  void start();  // the poller thread; nothing when servo.enabled is false
  void stop();   // joins the poller, then writes set point 0 and disables (one try each)

  // state ("off", "connecting", "connected", "lost"), the last error, the wanted state, the
  // amplifier's last status (bits, fault, temperature, actual speed) and counters.
  nlohmann::json status() const;
  // {"cmd":"drive","action":"status"|"enable"|"disable"|"reset"|"speed","deg_s":X}:
  // {"ok":true,...status} or {"ok":false,"error":"..."}.
  nlohmann::json handle(const nlohmann::json& request);

 private:
  enum State : int { kOff, kConnecting, kConnected, kLost };

  void run();
  bool connect();
  void poll();
  void drop_link(const core::Error& e);  // client mutex held
  void note_error(const core::Error& e);
  void wait_for(std::chrono::milliseconds d);
  nlohmann::json command(const std::string& action, double deg_s);

  config::ServoConfig config_;
  drivers::modbus::ModbusClientConfig client_config_;
  std::string peer_;

  std::mutex client_mutex_;  // client_ and every request on it
  std::optional<drivers::modbus::ModbusClient> client_;

  mutable std::mutex info_mutex_;  // everything below up to the counters
  std::string error_;
  bool want_enabled_;
  double want_speed_deg_s_;
  std::optional<drivers::modbus::ServoStatus> last_;
  core::MonoTime last_poll_{};

  std::atomic<int> state_{kOff};
  std::atomic<bool> link_failed_{false};  // a command saw the link fail: the poller reconnects
  std::atomic<std::uint64_t> polls_{0};
  std::atomic<std::uint64_t> poll_failures_{0};
  std::atomic<std::uint64_t> timeouts_{0};
  std::atomic<std::uint64_t> faults_{0};
  std::atomic<std::uint64_t> reconnects_{0};
  std::atomic<std::uint64_t> connect_failures_{0};
  std::atomic<std::uint64_t> commands_{0};
  std::atomic<std::uint64_t> command_failures_{0};

  std::mutex wake_mutex_;
  std::condition_variable wake_;
  bool wake_flag_ = false;  // a command asks for a poll now
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace yawscan::daemon
