// ModbusServoServer (see header): libmodbus receive/reply loops over TCP and a pty.
#include "yawscan/sim/modbus_servo_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "yawscan/drivers/file_io.hpp"
#include "yawscan/sim/sim_clock.hpp"

namespace yawscan::sim {

using core::ErrorCode;
namespace mb = drivers::modbus;

namespace {

constexpr int kPollMs = 20;  // how quickly stop() is noticed

}  // namespace

struct ModbusServoServer::Context {
  modbus_t* ctx = nullptr;
  modbus_mapping_t* map = nullptr;
  ~Context() {
    if (map != nullptr) modbus_mapping_free(map);
    if (ctx != nullptr) modbus_free(ctx);  // no modbus_close: the fds are ours
  }
};

ModbusServoServer::ModbusServoServer(ModbusServoServerConfig config)
    : config_(std::move(config)), ctx_(std::make_unique<Context>()), model_(config_.amplifier) {}

core::Expected<std::unique_ptr<ModbusServoServer>> ModbusServoServer::open(
    ModbusServoServerConfig config) {
  std::unique_ptr<ModbusServoServer> s(new ModbusServoServer(std::move(config)));
  const auto& c = s->config_;
  Context& x = *s->ctx_;
  x.map = modbus_mapping_new_start_address(0, 0, 0, 0, mb::kHoldingBase,
                                           static_cast<unsigned>(mb::kHoldingCount), mb::kInputBase,
                                           static_cast<unsigned>(mb::kInputCount));
  if (x.map == nullptr) {
    return core::make_error(ErrorCode::kIo,
                            std::string("modbus_mapping_new: ") + modbus_strerror(errno));
  }
  if (c.transport == ModbusServoServerConfig::Transport::kTcp) {
    x.ctx = modbus_new_tcp(c.host.c_str(), c.port);
    if (x.ctx == nullptr) {
      return core::make_error(ErrorCode::kInvalidArgument,
                              "simulated servo: bad listen address " + c.host);
    }
    const int fd = modbus_tcp_listen(x.ctx, 4);
    if (fd < 0) {
      return core::make_error(ErrorCode::kIo, "simulated servo: cannot listen on " + c.host + ":" +
                                                  std::to_string(c.port) + ": " +
                                                  modbus_strerror(errno));
    }
    s->listen_fd_ = drivers::UniqueFd(fd);
    ::fcntl(fd, F_SETFD, FD_CLOEXEC);
    sockaddr_in addr{};
    socklen_t len = sizeof addr;
    if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
      return core::make_error(ErrorCode::kIo,
                              std::string("simulated servo: getsockname: ") + std::strerror(errno));
    }
    s->port_ = ntohs(addr.sin_port);
  } else {
    drivers::UniqueFd master(::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
    if (!master.valid() || ::grantpt(master.get()) != 0 || ::unlockpt(master.get()) != 0) {
      return core::make_error(
          ErrorCode::kIo,
          std::string("simulated servo: cannot create a pty: ") + std::strerror(errno));
    }
    char name[128];
    if (::ptsname_r(master.get(), name, sizeof name) != 0)
      return core::make_error(ErrorCode::kIo, "simulated servo: ptsname failed");
    // Keeps the slave open so the master never reads EIO while no host has it open.
    drivers::UniqueFd keepalive(::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
    termios t{};
    ::tcgetattr(master.get(), &t);
    ::cfmakeraw(&t);  // the pair shares one termios: raw before any host opens the slave
    ::tcsetattr(master.get(), TCSANOW, &t);
    s->slave_path_ = name;
    s->link_path_ = c.link_path;
    if (!s->link_path_.empty()) {
      const std::string tmp = s->link_path_ + ".new";
      ::unlink(tmp.c_str());
      if (::symlink(name, tmp.c_str()) != 0 || ::rename(tmp.c_str(), s->link_path_.c_str()) != 0) {
        const int err = errno;
        s->link_path_.clear();
        return core::make_error(
            ErrorCode::kIo,
            drivers::errno_message("simulated servo: cannot link", c.link_path, err));
      }
    }
    // The RTU context only frames and checks CRCs; it talks through the master fd, so its
    // device name and line settings are never used.
    x.ctx = modbus_new_rtu(name, 115200, 'N', 8, 1);
    if (x.ctx == nullptr) {
      return core::make_error(ErrorCode::kIo, std::string("simulated servo: modbus_new_rtu: ") +
                                                  modbus_strerror(errno));
    }
    modbus_set_slave(x.ctx, c.slave_id);
    // A broken or foreign frame costs 20 ms of silence, not libmodbus's default 500 ms.
    modbus_set_byte_timeout(x.ctx, 0, 20'000);
    modbus_set_socket(x.ctx, master.get());
    s->master_ = std::move(master);
    s->slave_keepalive_ = std::move(keepalive);
  }
  return s;
}

ModbusServoServer::~ModbusServoServer() {
  stop();
  if (!link_path_.empty()) ::unlink(link_path_.c_str());
}

void ModbusServoServer::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "sim_servo");
    if (config_.transport == ModbusServoServerConfig::Transport::kTcp) {
      run_tcp();
    } else {
      run_rtu();
    }
  });
}

void ModbusServoServer::stop() {
  if (running_.exchange(false) && thread_.joinable()) thread_.join();
}

double ModbusServoServer::speed_at(core::MonoTime now) {
  std::lock_guard lock(mutex_);
  model_.update(now);
  return model_.actual_speed_deg_s();
}

double ModbusServoServer::angle_at(core::MonoTime now) {
  std::lock_guard lock(mutex_);
  model_.update(now);
  return model_.angle_deg();
}

bool ModbusServoServer::enabled() const {
  std::lock_guard lock(mutex_);
  return model_.enabled();
}

mb::ServoStatus ModbusServoServer::status() const {
  std::lock_guard lock(mutex_);
  return model_.status();
}

double ModbusServoServer::set_point_deg_s() const {
  std::lock_guard lock(mutex_);
  return model_.set_point_deg_s();
}

void ModbusServoServer::inject_fault(mb::FaultCode code) {
  std::lock_guard lock(mutex_);
  model_.update(sim_now());
  model_.inject_fault(code);
}

ModbusServoServer::Counters ModbusServoServer::counters() const {
  Counters c;
  c.requests_served = served_.load();
  c.requests_ignored = ignored_.load();
  c.bad_requests = bad_.load();
  c.connections = connections_.load();
  return c;
}

void ModbusServoServer::serve(const std::uint8_t* query, int length) {
  if (silent_.load()) {
    ignored_.fetch_add(1);
    return;
  }
  modbus_t* ctx = ctx_->ctx;
  modbus_mapping_t* map = ctx_->map;
  // A write takes effect before its answer leaves, as on a real amplifier: a host that reads
  // back after the answer sees it. Values come from the request itself; out-of-range requests
  // are left to modbus_reply, which answers them with an exception.
  const int h = modbus_get_header_length(ctx);
  const auto at = [&](int i) { return static_cast<std::uint16_t>((query[i] << 8) | query[i + 1]); };
  int addr = 0;
  int count = 0;
  int values = 0;  // index of the first value in `query`
  if (length >= h + 5 && query[h] == MODBUS_FC_WRITE_SINGLE_REGISTER) {
    addr = at(h + 1);
    count = 1;
    values = h + 3;
  } else if (length >= h + 6 && query[h] == MODBUS_FC_WRITE_MULTIPLE_REGISTERS) {
    addr = at(h + 1);
    count = at(h + 3);
    values = h + 6;
    if (query[h + 5] != 2 * count || length < values + 2 * count) count = 0;
  }
  if (addr < mb::kHoldingBase ||
      addr + count > mb::kHoldingBase + static_cast<int>(mb::kHoldingCount)) {
    count = 0;
  }
  {
    std::lock_guard lock(mutex_);
    model_.update(sim_now());
    for (int i = 0; i < count; ++i) {
      const int a = addr + i;
      const std::uint16_t v = at(values + 2 * i);
      if (a == mb::kRegControl) model_.write_control(v);
      if (a == mb::kRegSetPoint) model_.write_set_point(mb::decode_fixed(v, mb::kSpeedLsbDegS));
    }
    const mb::InputBlock in = mb::encode_status(model_.status());
    const mb::HoldingBlock hold = model_.holding();
    std::copy(in.begin(), in.end(), map->tab_input_registers);
    std::copy(hold.begin(), hold.end(), map->tab_registers);
  }
  if (modbus_reply(ctx, query, length, map) < 0) {
    bad_.fetch_add(1);
    return;
  }
  served_.fetch_add(1);
}

void ModbusServoServer::run_tcp() {
  std::vector<int> clients;
  std::uint8_t query[MODBUS_TCP_MAX_ADU_LENGTH];
  while (running_.load()) {
    std::vector<pollfd> fds;
    fds.push_back({listen_fd_.get(), POLLIN, 0});
    for (int c : clients) fds.push_back({c, POLLIN, 0});
    const int rc = ::poll(fds.data(), fds.size(), kPollMs);
    if (rc <= 0) continue;
    if ((fds[0].revents & POLLIN) != 0) {
      const int c = ::accept4(listen_fd_.get(), nullptr, nullptr, SOCK_CLOEXEC);
      if (c >= 0) {
        clients.push_back(c);
        connections_.fetch_add(1);
      }
    }
    for (std::size_t i = 1; i < fds.size(); ++i) {
      if (fds[i].revents == 0) continue;
      modbus_set_socket(ctx_->ctx, fds[i].fd);
      const int n = modbus_receive(ctx_->ctx, query);
      if (n > 0) {
        serve(query, n);
      } else if (n < 0) {
        // The client closed the connection (or sent garbage): drop it, as a real server does.
        if (errno != ECONNRESET) bad_.fetch_add(1);
        ::close(fds[i].fd);
        std::erase(clients, fds[i].fd);
      }
    }
  }
  for (int c : clients) ::close(c);
  modbus_set_socket(ctx_->ctx, -1);
}

void ModbusServoServer::run_rtu() {
  std::uint8_t query[MODBUS_RTU_MAX_ADU_LENGTH];
  while (running_.load()) {
    pollfd p{master_.get(), POLLIN, 0};
    const int rc = ::poll(&p, 1, kPollMs);
    if (rc <= 0 || (p.revents & POLLIN) == 0) continue;
    const int n = modbus_receive(ctx_->ctx, query);
    if (n > 0) {
      serve(query, n);
    } else if (n < 0) {
      bad_.fetch_add(1);  // a bad CRC or a broken frame: the line is flushed by libmodbus
      modbus_flush(ctx_->ctx);
    }
    // n == 0: a request for another slave id, ignored as on a shared RS-485 line.
  }
}

}  // namespace yawscan::sim
