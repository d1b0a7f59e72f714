// Abstract-namespace SOCK_SEQPACKET sockets and the hub (see header).
#include "yawscan/drivers/local_socket.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstddef>
#include <cstring>

namespace yawscan::drivers {

namespace {

core::Expected<sockaddr_un> abstract_address(const std::string& name, socklen_t& len) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (name.empty() || name.size() + 1 > sizeof a.sun_path) {
    return core::make_error(core::ErrorCode::kInvalidArgument,
                            "local socket name '" + name + "' is empty or too long");
  }
  a.sun_path[0] = '\0';
  std::memcpy(a.sun_path + 1, name.data(), name.size());
  len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size());
  return a;
}

tl::unexpected<core::Error> sys_error(const std::string& what) {
  const int err = errno;
  const core::ErrorCode code =
      err == ECONNREFUSED || err == ENOENT ? core::ErrorCode::kNotFound : core::ErrorCode::kIo;
  return core::make_error(code, what + ": " + std::strerror(err));
}

}  // namespace

core::Expected<UniqueFd> listen_local(const std::string& name) {
  socklen_t len = 0;
  auto addr = abstract_address(name, len);
  if (!addr) return tl::unexpected(addr.error());
  UniqueFd fd(::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!fd.valid()) return sys_error("socket");
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&*addr), len) != 0) {
    return sys_error("bind @" + name);
  }
  if (::listen(fd.get(), 16) != 0) return sys_error("listen @" + name);
  return fd;
}

core::Expected<UniqueFd> connect_local(const std::string& name) {
  socklen_t len = 0;
  auto addr = abstract_address(name, len);
  if (!addr) return tl::unexpected(addr.error());
  UniqueFd fd(::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0));
  if (!fd.valid()) return sys_error("socket");
  // Connected blocking (a local connect completes at once), then switched to non-blocking.
  if (::connect(fd.get(), reinterpret_cast<const sockaddr*>(&*addr), len) != 0) {
    return sys_error("connect @" + name);
  }
  const int flags = ::fcntl(fd.get(), F_GETFL);
  if (flags < 0 || ::fcntl(fd.get(), F_SETFL, flags | O_NONBLOCK) != 0) return sys_error("fcntl");
  return fd;
}

core::Expected<LocalHub> LocalHub::open(const std::string& name) {
  auto fd = listen_local(name);
  if (!fd) return tl::unexpected(fd.error());
  LocalHub hub;
  hub.name_ = name;
  hub.listener_ = std::move(*fd);
  return hub;
}

std::size_t LocalHub::poll_once(std::chrono::milliseconds timeout, const OnMessage& on_message) {
  std::vector<pollfd> fds;
  fds.reserve(peers_.size() + 1);
  fds.push_back({listener_.get(), POLLIN, 0});
  for (const auto& p : peers_) fds.push_back({p.get(), POLLIN, 0});
  if (::poll(fds.data(), fds.size(), static_cast<int>(timeout.count())) <= 0) return 0;

  std::size_t read = 0;
  std::vector<int> gone;
  std::array<std::uint8_t, 4096> buf{};
  for (std::size_t i = 1; i < fds.size(); ++i) {
    if (fds[i].revents == 0) continue;
    for (;;) {
      const ssize_t n = ::recv(fds[i].fd, buf.data(), buf.size(), MSG_DONTWAIT);
      if (n > 0) {
        ++read;
        if (on_message) on_message(fds[i].fd, {buf.data(), static_cast<std::size_t>(n)});
        continue;
      }
      if (n == 0 || (errno != EAGAIN && errno != EINTR)) gone.push_back(fds[i].fd);
      break;
    }
  }
  for (int fd : gone) drop_peer(fd);
  if (fds[0].revents & POLLIN) {
    for (;;) {
      const int fd = ::accept4(listener_.get(), nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
      if (fd < 0) break;
      peers_.emplace_back(fd);
    }
  }
  return read;
}

bool LocalHub::send_to(int peer_fd, std::span<const std::uint8_t> message) {
  const ssize_t n = ::send(peer_fd, message.data(), message.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(message.size())) return true;
  if (n < 0 && (errno == EAGAIN || errno == ENOBUFS)) {
    ++dropped_;
  } else {
    drop_peer(peer_fd);
  }
  return false;
}

void LocalHub::broadcast(std::span<const std::uint8_t> message, int except_fd) {
  std::vector<int> targets;
  targets.reserve(peers_.size());
  for (const auto& p : peers_) {
    if (p.get() != except_fd) targets.push_back(p.get());
  }
  for (int fd : targets) send_to(fd, message);
}

std::vector<int> LocalHub::poll_fds() const {
  std::vector<int> fds{listener_.get()};
  for (const auto& p : peers_) fds.push_back(p.get());
  return fds;
}

void LocalHub::drop_peer(int fd) {
  peers_.erase(std::remove_if(peers_.begin(), peers_.end(),
                              [fd](const UniqueFd& p) { return p.get() == fd; }),
               peers_.end());
}

}  // namespace yawscan::drivers
