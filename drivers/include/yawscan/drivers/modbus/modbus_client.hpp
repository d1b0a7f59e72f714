// A thin libmodbus client for the scanDrive servo amplifier, over Modbus TCP or RTU: reads the
// status block, writes enable/disable, fault reset and the speed set point, with a response
// timeout and retries per request. Every failure is a core::Error naming the peer, the slave id
// and libmodbus's reason. Not thread-safe: one owner (daemon::ServoLink) serialises calls.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "yawscan/core/error.hpp"
#include "yawscan/drivers/modbus/servo_registers.hpp"

namespace yawscan::drivers::modbus {

struct ModbusClientConfig {
  enum class Transport { kTcp, kRtu };
  Transport transport = Transport::kTcp;
  std::string host = "127.0.0.1";  // tcp: an address or a name
  int port = 502;                  // tcp
  std::string device;              // rtu: the serial port
  int baud = 115200;               // rtu, 8 data bits, 1 stop bit
  char parity = 'E';               // rtu: 'N', 'E' or 'O'
  int slave_id = 1;
  std::chrono::milliseconds timeout{100};  // response timeout of one try
  int retries = 2;                         // extra tries per request
  double max_speed_deg_s = 360.0;          // set points beyond this are refused
};

class ModbusClient {
 public:
  struct Counters {
    std::uint64_t requests = 0;  // tries on the wire, retries included
    std::uint64_t retries = 0;
    std::uint64_t timeouts = 0;  // tries that got no answer in time
    std::uint64_t failures = 0;  // requests that failed after every try
  };

  // Creates the context and connects (TCP connect or opening the serial port).
  static core::Expected<ModbusClient> open(const ModbusClientConfig& config);

  ModbusClient(ModbusClient&&) noexcept;
  ModbusClient& operator=(ModbusClient&&) noexcept;
  ~ModbusClient();

  // "tcp 127.0.0.1:502 slave 1" or "rtu /dev/scandrive 115200 8E1 slave 1".
  const std::string& peer() const { return peer_; }
  const ModbusClientConfig& config() const { return config_; }
  Counters counters() const { return counters_; }
  // Extra tries per request from now on (a quick last word on shutdown uses 0).
  void set_retries(int retries) { config_.retries = retries < 0 ? 0 : retries; }

  core::Expected<ServoStatus> read_status();    // FC 04, input registers 0..3
  core::Expected<ServoCommand> read_command();  // FC 03, holding registers 0..1
  core::Expected<void> set_enabled(bool on);    // FC 06, control word
  core::Expected<void> reset_fault();           // FC 06, control word = fault reset (disabled)
  // FC 06, set point. Refuses (kInvalidArgument, nothing sent) a speed that is not finite or
  // whose magnitude exceeds max_speed_deg_s.
  core::Expected<void> set_speed(double deg_s);
  // Closes and connects again (after the link was lost).
  core::Expected<void> reconnect();

 private:
  struct Context;  // owns libmodbus's modbus_t, kept out of this header
  ModbusClient(ModbusClientConfig config, std::unique_ptr<Context> ctx, std::string peer);
  template <class F>
  core::Expected<void> transact(const std::string& what, F&& request);
  core::Error failure(const std::string& what, int err, int tries) const;

  ModbusClientConfig config_;
  std::unique_ptr<Context> ctx_;
  std::string peer_;
  Counters counters_;
};

}  // namespace yawscan::drivers::modbus
