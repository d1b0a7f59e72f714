// Local SOCK_SEQPACKET sockets in Linux's abstract namespace (no file, gone with the process):
// the transport of the simulator's user-space CAN bus and GPIO chip. Messages keep their
// boundaries and arrive whole or not at all. A LocalHub is the server side: it accepts any number
// of peers and fans messages out to them.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "yawscan/core/error.hpp"
#include "yawscan/drivers/unique_fd.hpp"

namespace yawscan::drivers {

// `name` is the abstract address without its leading NUL, e.g. "yawscan/can/sim".
core::Expected<UniqueFd> listen_local(const std::string& name);
core::Expected<UniqueFd> connect_local(const std::string& name);  // non-blocking, CLOEXEC

class LocalHub {
 public:
  using OnMessage = std::function<void(int peer_fd, std::span<const std::uint8_t> message)>;

  static core::Expected<LocalHub> open(const std::string& name);

  // Waits up to `timeout` for activity, accepts new peers, reads every pending message and
  // hands it to `on_message`. Peers that hang up are dropped. Returns the messages read.
  std::size_t poll_once(std::chrono::milliseconds timeout, const OnMessage& on_message);
  // Sends to every peer but `except_fd`; a peer whose queue is full misses the message (counted),
  // as a CAN node that cannot keep up would; a peer that is gone is dropped.
  void broadcast(std::span<const std::uint8_t> message, int except_fd = -1);
  // Sends to one peer; false if it could not take it.
  bool send_to(int peer_fd, std::span<const std::uint8_t> message);

  // The listener and every peer, for a caller that polls without holding the hub (poll_once(0)
  // then does the work).
  std::vector<int> poll_fds() const;
  std::size_t peers() const { return peers_.size(); }
  std::uint64_t dropped() const { return dropped_; }
  const std::string& name() const { return name_; }

 private:
  void drop_peer(int fd);

  std::string name_;
  UniqueFd listener_;
  std::vector<UniqueFd> peers_;
  std::uint64_t dropped_ = 0;
};

}  // namespace yawscan::drivers
