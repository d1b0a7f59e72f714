// CanHub (see header).
#include "yawscan/sim/can_hub.hpp"

#include <poll.h>

#include <array>

#include "yawscan/drivers/can/user_can_wire.hpp"
#include "yawscan/sim/sim_clock.hpp"

namespace yawscan::sim {

namespace can = drivers::can;

core::Expected<std::unique_ptr<CanHub>> CanHub::open(const std::string& bus, std::uint32_t seed) {
  auto hub = drivers::LocalHub::open(can::user_can_address(bus));
  if (!hub) {
    return core::make_error(hub.error().code, "CAN hub '" + bus + "': " + hub.error().message +
                                                  " (another simulator on the same bus?)");
  }
  return std::unique_ptr<CanHub>(new CanHub(bus, std::move(*hub), nullptr, seed));
}

core::Expected<std::unique_ptr<CanHub>> CanHub::open_kernel(const std::string& interface,
                                                            std::uint32_t seed) {
  auto bus = can::open_socketcan(interface, {});
  if (!bus) return tl::unexpected(bus.error());
  return std::unique_ptr<CanHub>(new CanHub(interface, std::nullopt, std::move(*bus), seed));
}

CanHub::CanHub(std::string bus, std::optional<drivers::LocalHub> hub,
               std::unique_ptr<drivers::can::CanBus> kernel, std::uint32_t seed)
    : bus_(std::move(bus)), hub_(std::move(hub)), kernel_(std::move(kernel)), rng_(seed) {}

CanHub::~CanHub() { stop(); }

void CanHub::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { kernel_ ? run_kernel() : run(); });
}

void CanHub::stop() {
  if (running_.exchange(false) && thread_.joinable()) thread_.join();
}

void CanHub::add_listener(Listener listener) { listeners_.push_back(std::move(listener)); }

bool CanHub::deliverable() {
  if (silent_) {
    ++counters_.silenced;
    return false;
  }
  if (loss_ > 0.0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < loss_) {
    ++counters_.lost;
    return false;
  }
  return true;
}

void CanHub::send(const can_frame& frame) {
  std::lock_guard lock(mutex_);
  ++counters_.from_devices;
  if (!deliverable()) return;
  if (kernel_) {
    if (kernel_->send(frame)) ++counters_.delivered;  // a full queue loses it, as on a wire
    return;
  }
  const can::UserCanMessage m = can::pack_user_can(frame, sim_now());
  hub_->broadcast(m);
  counters_.delivered += hub_->peers();
}

void CanHub::run_kernel() {
  std::array<can::CanRx, 32> batch{};
  while (running_.load(std::memory_order_acquire)) {
    pollfd p{kernel_->fd(), POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    const can::ReceiveResult r = kernel_->receive(batch);
    if (r.error != 0) {  // the interface went away: poll() would report it at once, forever
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    std::size_t kept = 0;
    {
      std::lock_guard lock(mutex_);
      for (std::size_t i = 0; i < r.count; ++i) {
        ++counters_.from_nodes;
        if (deliverable()) batch[kept++] = batch[i];
      }
    }
    for (std::size_t i = 0; i < kept; ++i) {
      for (const auto& l : listeners_) l(batch[i]);
    }
  }
}

void CanHub::run() {
  while (running_.load(std::memory_order_acquire)) {
    std::vector<pollfd> fds;
    {
      std::lock_guard lock(mutex_);
      for (int fd : hub_->poll_fds()) fds.push_back({fd, POLLIN, 0});
    }
    if (::poll(fds.data(), fds.size(), 20) <= 0) continue;
    std::vector<can::CanRx> heard;
    {
      std::lock_guard lock(mutex_);
      hub_->poll_once(std::chrono::milliseconds(0), [&](int from, std::span<const std::uint8_t> m) {
        auto rx = can::unpack_user_can(m);
        if (!rx) return;
        ++counters_.from_nodes;
        if (!deliverable()) return;
        rx->time = sim_now();
        const can::UserCanMessage out = can::pack_user_can(rx->frame, rx->time);
        hub_->broadcast(out, from);
        counters_.delivered += hub_->peers() - 1;
        heard.push_back(*rx);
      });
      counters_.nodes = hub_->peers();
    }
    for (const auto& rx : heard) {
      for (const auto& l : listeners_) l(rx);
    }
  }
}

void CanHub::set_loss(double probability) {
  std::lock_guard lock(mutex_);
  loss_ = probability;
}

void CanHub::set_silent(bool silent) {
  std::lock_guard lock(mutex_);
  silent_ = silent;
}

CanHub::Counters CanHub::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

}  // namespace yawscan::sim
