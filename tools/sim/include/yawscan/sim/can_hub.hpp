// The simulator's user-space CAN bus: a hub on "yawscan/can/<bus>" (drivers/can/user_can_wire.hpp)
// that stamps every frame and delivers it to every node but its sender, like a wire. Simulated
// devices in this process send with send() and hear the other nodes through a listener. Faults:
// frame loss (each delivery lost with a probability) and a silent bus (nothing delivered).
// open_kernel() puts the same devices on a kernel interface instead (vcan0 in the kernel-HIL VM):
// their frames go out on a SocketCAN socket and the kernel stamps what the daemon receives.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "yawscan/core/error.hpp"
#include "yawscan/drivers/can/can_bus.hpp"
#include "yawscan/drivers/can/can_types.hpp"
#include "yawscan/drivers/local_socket.hpp"

namespace yawscan::sim {

class CanHub {
 public:
  using Listener = std::function<void(const drivers::can::CanRx&)>;
  struct Counters {
    std::uint64_t from_devices = 0;  // frames sent by this process's devices
    std::uint64_t from_nodes = 0;    // frames received from connected nodes (the daemon)
    std::uint64_t delivered = 0;     // frame deliveries to nodes
    std::uint64_t lost = 0;          // deliveries lost by the loss fault
    std::uint64_t silenced = 0;      // frames swallowed while silent
    std::size_t nodes = 0;
  };

  static core::Expected<std::unique_ptr<CanHub>> open(const std::string& bus,
                                                      std::uint32_t seed = 1);
  // The devices on SocketCAN interface `interface` (the other nodes are whoever is on it).
  static core::Expected<std::unique_ptr<CanHub>> open_kernel(const std::string& interface,
                                                             std::uint32_t seed = 1);
  ~CanHub();

  void start();
  void stop();
  // Thread-safe: stamps the frame now and delivers it to every node and every listener.
  void send(const can_frame& frame);
  // Called on the hub's thread for every frame a node sent. Add before start().
  void add_listener(Listener listener);

  void set_loss(double probability);
  void set_silent(bool silent);
  Counters counters() const;
  const std::string& bus() const { return bus_; }

 private:
  CanHub(std::string bus, std::optional<drivers::LocalHub> hub,
         std::unique_ptr<drivers::can::CanBus> kernel, std::uint32_t seed);
  bool deliverable();  // under mutex_: the faults' verdict on one delivery
  void run();
  void run_kernel();

  std::string bus_;
  mutable std::mutex mutex_;  // hub_, rng_, counters_ (device threads vs. the hub thread)
  std::optional<drivers::LocalHub> hub_;          // the user-space bus, or
  std::unique_ptr<drivers::can::CanBus> kernel_;  // a kernel interface
  std::mt19937 rng_;
  double loss_ = 0.0;
  bool silent_ = false;
  Counters counters_;
  std::vector<Listener> listeners_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace yawscan::sim
