// The live point stream's TCP server (docs/protocols.md "Point stream"; paper 000 §5): its own
// normal-priority thread takes the assembler's points and markers from `assembler.stream`,
// cuts them into blocks (one per LMS line), encodes each once per view (frame, decimation) and
// queues it to every subscribed client. epoll, non-blocking sockets; each client has a bounded
// queue: one that does not keep up loses its oldest blocks (counted, and told by a gap message),
// never anyone else's, and the assembler never waits. Clients can only subscribe: nothing they
// send changes the daemon.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "yawscan/config/sections.hpp"
#include "yawscan/core/error.hpp"
#include "yawscan/daemon/rt/event_bell.hpp"
#include "yawscan/daemon/rt/spsc_ring.hpp"
#include "yawscan/daemon/stream_item.hpp"
#include "yawscan/drivers/stream/stream_client.hpp"
#include "yawscan/drivers/unique_fd.hpp"

namespace yawscan::daemon {

// The hello's description: sensor, pattern, mount and daemon version, as JSON.
nlohmann::json stream_description(const config::YawscanConfig& config);

class StreamServer;

// A stream server for an offline tool (normal scheduling; `base`'s other settings) on "HOST:PORT"
// (port 0: any free one), started; `on_listening` hears its endpoint; it returns once
// `wait_clients` clients subscribed, or fails after `wait_timeout`.
core::Expected<std::unique_ptr<StreamServer>> serve_offline(
    const config::StreamConfig& base, const std::string& serve, nlohmann::json description,
    int wait_clients, std::chrono::seconds wait_timeout,
    const std::function<void(const std::string&)>& on_listening);

class StreamServer {
 public:
  // Binds and listens (stream.bind, stream.port; port 0 picks a free one) and reserves the ring.
  static core::Expected<std::unique_ptr<StreamServer>> open(const config::StreamConfig& config,
                                                            nlohmann::json description);
  ~StreamServer();  // stops; clients get an error message (shutting down) and are closed

  void start();
  void stop();
  // The clients get what is queued for them (up to `timeout`), then the server stops.
  void finish(std::chrono::milliseconds timeout);

  // The assembler's side: push items, then ring the bell.
  SpscRing<StreamItem>& ring() { return ring_; }
  EventBell& bell() { return bell_; }

  // The address it listens on (the real port when stream.port is 0).
  const drivers::stream::Endpoint& endpoint() const { return endpoint_; }
  // For hellos from now on (a pattern switch changes it). Any thread.
  void set_description(nlohmann::json description);

  nlohmann::json status() const;  // any thread
  std::uint32_t subscribed_clients() const {
    return counters_.subscribed.load(std::memory_order_relaxed);
  }
  // Offline feeders (a replay, the simulated reconstruction), before each push: wait while the
  // ring is over half full or the clients' queues hold over half of one client's, so that nothing
  // is dropped on the way in nor, for a client that keeps reading, on the way out (one that stops
  // reading is closed by stream.idle_timeout_s); not while the server is stopped.
  void wait_for_room();
  // Nothing waits in the ring or in any client's queue (as of the thread's last turn).
  bool drained() const {
    return ring_.size_approx() == 0 && counters_.queued.load(std::memory_order_relaxed) == 0;
  }

  struct Impl;  // the server thread's state (stream_server.cpp)

 private:
  StreamServer(const config::StreamConfig& config, drivers::UniqueFd listen_fd,
               drivers::stream::Endpoint endpoint, nlohmann::json description);
  void run();

  config::StreamConfig config_;
  drivers::UniqueFd listen_fd_;
  drivers::stream::Endpoint endpoint_;
  SpscRing<StreamItem> ring_;
  EventBell bell_;
  drivers::UniqueFd wake_fd_;  // eventfd: stop() wakes epoll
  std::atomic<bool> running_{false};
  std::atomic<bool> realtime_{false};  // the thread got stream.priority
  std::unique_ptr<Impl> impl_;         // the thread's state (clients, blocks)
  std::thread thread_;
  mutable std::mutex description_mutex_;
  std::string description_;

  struct Counters {
    std::atomic<std::uint64_t> accepted{0}, refused{0}, closed{0}, malformed{0}, idle{0};
    std::atomic<std::uint64_t> points_in{0}, blocks{0}, markers{0};
    std::atomic<std::uint64_t> bytes_sent{0}, dropped_blocks{0}, gaps{0}, encodings{0};
    std::atomic<std::uint32_t> clients{0}, subscribed{0};
    std::atomic<std::uint64_t> queued{1};  // data messages in all queues (1 until first served)
  };
  Counters counters_;
  mutable std::mutex clients_mutex_;  // the per-client status snapshot
  nlohmann::json clients_status_ = nlohmann::json::array();
  nlohmann::json latency_status_ = nullptr;
};

}  // namespace yawscan::daemon
