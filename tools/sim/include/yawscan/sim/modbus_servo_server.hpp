// The simulated servo amplifier as a real libmodbus server on its own thread: Modbus TCP on a
// loopback port (port 0 picks a free one, see port()) or Modbus RTU on a pseudo-terminal it
// creates (the host opens device_path(), a symlink if one was asked for). Requests map to a
// ServoAmplifier under a mutex. Fault switches: silence (requests are read and dropped, so the
// host times out) and a latched fault code. The accessors are thread-safe and cheap enough for
// an encoder simulation calling them 1000 times a second.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "yawscan/core/error.hpp"
#include "yawscan/core/time.hpp"
#include "yawscan/drivers/unique_fd.hpp"
#include "yawscan/sim/servo_amplifier.hpp"

namespace yawscan::sim {

struct ModbusServoServerConfig {
  enum class Transport { kTcp, kRtu };
  Transport transport = Transport::kTcp;
  std::string host = "127.0.0.1";  // tcp: the address it listens on
  int port = 0;                    // tcp: 0 = a free port, reported by port()
  std::string link_path;           // rtu: optional symlink to the pty slave
  int slave_id = 1;                // rtu: requests for other ids are ignored
  ServoAmplifierConfig amplifier;
};

class ModbusServoServer {
 public:
  struct Counters {
    std::uint64_t requests_served = 0;
    std::uint64_t requests_ignored = 0;  // read and dropped while silent
    std::uint64_t bad_requests = 0;      // framing/CRC errors
    std::uint64_t connections = 0;       // tcp clients accepted
  };

  // Listens (tcp) or creates the pty (rtu); the thread starts with start().
  static core::Expected<std::unique_ptr<ModbusServoServer>> open(ModbusServoServerConfig config);
  ~ModbusServoServer();
  ModbusServoServer(const ModbusServoServer&) = delete;
  ModbusServoServer& operator=(const ModbusServoServer&) = delete;

  void start();
  void stop();

  int port() const { return port_; }  // tcp
  // rtu: the path a host opens (link_path if given, else the pty slave).
  const std::string& device_path() const { return link_path_.empty() ? slave_path_ : link_path_; }
  const std::string& slave_path() const { return slave_path_; }

  // Thread-safe. speed_at/angle_at advance the model to `now` (CLOCK_MONOTONIC) first.
  double speed_at(core::MonoTime now);
  double angle_at(core::MonoTime now);  // unwrapped drive angle, deg
  bool enabled() const;
  drivers::modbus::ServoStatus status() const;  // as at the last advance
  double set_point_deg_s() const;

  // Fault switches.
  void set_silent(bool silent) { silent_.store(silent); }  // stop answering: a timeout fault
  void inject_fault(drivers::modbus::FaultCode code);      // latched until a fault reset
  Counters counters() const;

 private:
  explicit ModbusServoServer(ModbusServoServerConfig config);
  void run_tcp();
  void run_rtu();
  // One received request: the reply (or nothing while silent), then the registers to the model.
  void serve(const std::uint8_t* query, int length);

  struct Context;
  ModbusServoServerConfig config_;
  std::unique_ptr<Context> ctx_;  // libmodbus context and register mapping (server thread)
  drivers::UniqueFd listen_fd_;   // tcp
  drivers::UniqueFd master_;      // rtu: the pty master
  drivers::UniqueFd slave_keepalive_;
  std::string slave_path_;
  std::string link_path_;
  int port_ = 0;

  mutable std::mutex mutex_;  // model_
  ServoAmplifier model_;
  std::atomic<bool> silent_{false};
  std::atomic<std::uint64_t> served_{0};
  std::atomic<std::uint64_t> ignored_{0};
  std::atomic<std::uint64_t> bad_{0};
  std::atomic<std::uint64_t> connections_{0};
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace yawscan::sim
