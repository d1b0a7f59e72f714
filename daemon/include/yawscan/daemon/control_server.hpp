// The daemon's Unix control socket: a normal-priority thread polls the listening socket and up
// to `max_clients` connections, frames requests by line and answers each with the handler's
// reply. File permissions (mode, group) decide who may connect.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "yawscan/core/error.hpp"
#include "yawscan/drivers/unique_fd.hpp"

namespace yawscan::daemon {

class ControlServer {
 public:
  using Handler = std::function<nlohmann::json(const nlohmann::json& request)>;

  struct Options {
    std::string path;
    std::uint32_t mode = 0660;
    std::string group;  // empty: keep the process's group
    std::size_t max_clients = 16;
  };

  // Binds the socket (creating its directory). Refuses when another daemon answers there;
  // a stale socket file is replaced.
  static core::Expected<std::unique_ptr<ControlServer>> open(Options options, Handler handler);
  ~ControlServer();  // stops, closes and removes the socket file

  void start();
  void stop();
  const std::string& path() const { return options_.path; }

 private:
  ControlServer(Options options, Handler handler, drivers::UniqueFd listen_fd,
                drivers::UniqueFd wake_fd);
  void run();

  Options options_;
  Handler handler_;
  drivers::UniqueFd listen_fd_;
  drivers::UniqueFd wake_fd_;  // eventfd: stop() wakes poll()
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace yawscan::daemon
