// The reconstruction's live point stream (docs/protocols.md "Point stream"): the daemon's
// StreamServer fed with every scan the loop makes, as it makes it — a stop's once registered
// (the model as it grows, its movers masked) and each made on the way, placed where the loop
// localised the robot — line by line with a line end after each and a scan start and end round
// each, in the model's frame (the stream's world frame). The run is faster than real time, so
// instead of dropping points publish() waits for the server's ring and its clients' queues
// (StreamServer::wait_for_room: a client that stops reading is closed by the idle timeout).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "yawscan/core/cloud.hpp"
#include "yawscan/core/error.hpp"
#include "yawscan/daemon/stream_server.hpp"

namespace yawscan::sim {

class ReconstructStream {
 public:
  // Serves on "HOST:PORT" (port 0: any free one) and returns once `wait_clients` subscribed.
  static core::Expected<std::unique_ptr<ReconstructStream>> open(
      const std::string& serve, int wait_clients, std::chrono::seconds wait_timeout,
      const std::function<void(const std::string& endpoint)>& on_listening = {});

  // One scan, in the model's frame (points, origin and track); numbered in the order published.
  void publish(const core::Cloud& cloud);
  // The clients get what is queued for them (up to `timeout`), then the server closes.
  void finish(std::chrono::milliseconds timeout);

  std::uint32_t published() const { return next_scan_; }
  daemon::StreamServer& server() { return *server_; }

 private:
  explicit ReconstructStream(std::unique_ptr<daemon::StreamServer> server)
      : server_(std::move(server)) {}
  void push(const daemon::StreamItem& item);
  std::unique_ptr<daemon::StreamServer> server_;
  std::uint32_t next_scan_ = 0;
};

}  // namespace yawscan::sim
