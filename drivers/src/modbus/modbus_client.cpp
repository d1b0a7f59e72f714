// ModbusClient (see header): libmodbus calls, retries and error sentences.
#include "yawscan/drivers/modbus/modbus_client.hpp"

#include <modbus/modbus.h>

#include <cerrno>
#include <cmath>
#include <cstdio>

namespace yawscan::drivers::modbus {

using core::ErrorCode;

namespace {

bool is_exception(int err) { return err >= EMBXILFUN && err <= EMBXGTAR; }

bool is_broken_link(int err) {
  return err == ECONNRESET || err == EPIPE || err == EBADF || err == ENOTCONN ||
         err == ECONNREFUSED || err == EIO;
}

std::string describe(const ModbusClientConfig& c) {
  if (c.transport == ModbusClientConfig::Transport::kTcp) {
    return "tcp " + c.host + ":" + std::to_string(c.port) + " slave " + std::to_string(c.slave_id);
  }
  return "rtu " + c.device + " " + std::to_string(c.baud) + " 8" + std::string(1, c.parity) +
         "1 slave " + std::to_string(c.slave_id);
}

void set_timeouts(modbus_t* ctx, std::chrono::milliseconds t) {
  const auto ms = static_cast<std::uint32_t>(t.count());
  modbus_set_response_timeout(ctx, ms / 1000, (ms % 1000) * 1000);
  modbus_set_byte_timeout(ctx, ms / 1000, (ms % 1000) * 1000);
}

}  // namespace

struct ModbusClient::Context {
  modbus_t* ctx = nullptr;
  explicit Context(modbus_t* c) : ctx(c) {}
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  ~Context() {
    modbus_close(ctx);
    modbus_free(ctx);
  }
  modbus_t* get() const { return ctx; }
};

ModbusClient::ModbusClient(ModbusClientConfig config, std::unique_ptr<Context> ctx,
                           std::string peer)
    : config_(std::move(config)), ctx_(std::move(ctx)), peer_(std::move(peer)) {}

ModbusClient::ModbusClient(ModbusClient&&) noexcept = default;
ModbusClient& ModbusClient::operator=(ModbusClient&&) noexcept = default;
ModbusClient::~ModbusClient() = default;

core::Expected<ModbusClient> ModbusClient::open(const ModbusClientConfig& config) {
  const std::string peer = describe(config);
  if (config.slave_id < 1 || config.slave_id > 247) {
    return core::make_error(ErrorCode::kInvalidArgument,
                            peer + ": slave id must be 1..247 (servo.slave_id)");
  }
  if (config.timeout.count() <= 0 || config.retries < 0) {
    return core::make_error(ErrorCode::kInvalidArgument,
                            peer + ": timeout must be positive and retries not negative");
  }
  modbus_t* raw = nullptr;
  if (config.transport == ModbusClientConfig::Transport::kTcp) {
    const std::string service = std::to_string(config.port);
    raw = modbus_new_tcp_pi(config.host.c_str(), service.c_str());
  } else {
    if (config.parity != 'N' && config.parity != 'E' && config.parity != 'O') {
      return core::make_error(ErrorCode::kInvalidArgument,
                              peer + ": parity must be N, E or O (servo.parity)");
    }
    raw = modbus_new_rtu(config.device.c_str(), config.baud, config.parity, 8, 1);
  }
  if (raw == nullptr) {
    return core::make_error(ErrorCode::kInvalidArgument, "cannot create a Modbus context for " +
                                                             peer + ": " + modbus_strerror(errno));
  }
  auto ctx = std::make_unique<Context>(raw);
  modbus_set_slave(raw, config.slave_id);
  modbus_set_error_recovery(raw, MODBUS_ERROR_RECOVERY_NONE);  // retries are ours
  set_timeouts(raw, config.timeout);
  if (modbus_connect(raw) != 0) {
    const int err = errno;
    const ErrorCode code = err == ENOENT                     ? ErrorCode::kNotFound
                           : (err == EACCES || err == EPERM) ? ErrorCode::kPermission
                           : err == ETIMEDOUT                ? ErrorCode::kTimeout
                                                             : ErrorCode::kIo;
    const char* hint = config.transport == ModbusClientConfig::Transport::kTcp
                           ? " (is the amplifier powered and servo.host/servo.port right?)"
                           : " (is servo.device the amplifier's RS-485 adapter?)";
    return core::make_error(code, "cannot connect to the servo amplifier at " + peer + ": " +
                                      modbus_strerror(err) + hint);
  }
  return ModbusClient(config, std::move(ctx), peer);
}

core::Error ModbusClient::failure(const std::string& what, int err, int tries) const {
  ErrorCode code = ErrorCode::kIo;
  std::string hint;
  if (err == ETIMEDOUT) {
    code = ErrorCode::kTimeout;
    hint = " (no answer within " + std::to_string(config_.timeout.count()) +
           " ms; check the wiring, servo.slave_id" +
           (config_.transport == ModbusClientConfig::Transport::kRtu ? ", baud and parity" : "") +
           ")";
  } else if (is_exception(err)) {
    code = ErrorCode::kRefused;
    hint = " (the amplifier answered with a Modbus exception)";
  } else if (err == EMBBADCRC || err == EMBBADDATA || err == EMBBADSLAVE || err == EMBMDATA) {
    code = ErrorCode::kParse;
  }
  return core::Error{code, what + " on " + peer_ + " failed after " + std::to_string(tries) +
                               (tries == 1 ? " try: " : " tries: ") + modbus_strerror(err) + hint};
}

template <class F>
core::Expected<void> ModbusClient::transact(const std::string& what, F&& request) {
  int err = 0;
  int tries = 0;
  for (int attempt = 0; attempt <= config_.retries; ++attempt) {
    if (attempt > 0) {
      ++counters_.retries;
      modbus_flush(ctx_->get());  // a late answer to the last try must not pass for this one
    }
    ++counters_.requests;
    ++tries;
    errno = 0;
    if (request(ctx_->get())) return {};
    err = errno;
    if (err == ETIMEDOUT) ++counters_.timeouts;
    if (is_exception(err)) break;  // the amplifier answered: asking again changes nothing
    if (is_broken_link(err)) {
      // TCP peer gone or port vanished: one reconnect per try, then the next try.
      modbus_close(ctx_->get());
      if (modbus_connect(ctx_->get()) != 0) err = errno;
    }
  }
  ++counters_.failures;
  return tl::unexpected(failure(what, err, tries));
}

core::Expected<ServoStatus> ModbusClient::read_status() {
  InputBlock block{};
  auto ok = transact("reading the status registers", [&](modbus_t* ctx) {
    const int n =
        modbus_read_input_registers(ctx, kInputBase, static_cast<int>(kInputCount), block.data());
    if (n >= 0 && n != static_cast<int>(kInputCount)) errno = EMBMDATA;
    return n == static_cast<int>(kInputCount);
  });
  if (!ok) return tl::unexpected(ok.error());
  return decode_status(block);
}

core::Expected<ServoCommand> ModbusClient::read_command() {
  HoldingBlock block{};
  auto ok = transact("reading the command registers", [&](modbus_t* ctx) {
    const int n =
        modbus_read_registers(ctx, kHoldingBase, static_cast<int>(kHoldingCount), block.data());
    if (n >= 0 && n != static_cast<int>(kHoldingCount)) errno = EMBMDATA;
    return n == static_cast<int>(kHoldingCount);
  });
  if (!ok) return tl::unexpected(ok.error());
  return decode_command(block);
}

core::Expected<void> ModbusClient::set_enabled(bool on) {
  const std::uint16_t word = on ? kCtlEnable : 0;
  return transact(on ? "enabling the drive" : "disabling the drive", [&](modbus_t* ctx) {
    return modbus_write_register(ctx, kRegControl, word) == 1;
  });
}

core::Expected<void> ModbusClient::reset_fault() {
  return transact("resetting the amplifier's fault", [&](modbus_t* ctx) {
    return modbus_write_register(ctx, kRegControl, kCtlFaultReset) == 1;
  });
}

core::Expected<void> ModbusClient::set_speed(double deg_s) {
  if (!std::isfinite(deg_s) || std::fabs(deg_s) > config_.max_speed_deg_s) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "speed set point %.1f deg/s refused: its magnitude must be at most %.1f deg/s "
                  "(servo.max_speed_deg_s)",
                  deg_s, config_.max_speed_deg_s);
    return core::make_error(ErrorCode::kInvalidArgument, buf);
  }
  const std::uint16_t reg = encode_fixed(deg_s, kSpeedLsbDegS);
  return transact("writing the speed set point", [&](modbus_t* ctx) {
    return modbus_write_register(ctx, kRegSetPoint, reg) == 1;
  });
}

core::Expected<void> ModbusClient::reconnect() {
  modbus_close(ctx_->get());
  if (modbus_connect(ctx_->get()) != 0) {
    const int err = errno;
    return core::make_error(
        err == ETIMEDOUT ? ErrorCode::kTimeout : ErrorCode::kIo,
        "cannot reconnect to the servo amplifier at " + peer_ + ": " + modbus_strerror(err));
  }
  return {};
}

}  // namespace yawscan::drivers::modbus
