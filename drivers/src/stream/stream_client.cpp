// StreamClient (see header).
#include "yawscan/drivers/stream/stream_client.hpp"

#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>

#include "yawscan/drivers/clock.hpp"

namespace yawscan::drivers::stream {

using Code = core::ErrorCode;  // stream::ErrorCode is the wire enum
using core::make_error;

std::string Endpoint::to_string() const {
  const bool v6 = host.find(':') != std::string::npos;
  return (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

core::Expected<Endpoint> parse_endpoint(const std::string& text) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos) {
    return make_error(Code::kInvalidArgument,
                      "'" + text + "' is not HOST:PORT (e.g. 127.0.0.1:5417)");
  }
  Endpoint e;
  e.host = text.substr(0, colon);
  if (e.host.size() >= 2 && e.host.front() == '[' && e.host.back() == ']')
    e.host = e.host.substr(1, e.host.size() - 2);
  if (e.host.empty()) e.host = "127.0.0.1";
  const std::string port = text.substr(colon + 1);
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (ec != std::errc{} || end != port.data() + port.size() || value == 0 || value > 65535) {
    return make_error(Code::kInvalidArgument,
                      "'" + port + "' is not a port number (1..65535) in '" + text + "'");
  }
  e.port = static_cast<std::uint16_t>(value);
  return e;
}

namespace {

core::Expected<UniqueFd> connect_tcp(const Endpoint& server, std::chrono::milliseconds timeout,
                                     int rcvbuf) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(server.port);
  if (const int rc = ::getaddrinfo(server.host.c_str(), port.c_str(), &hints, &found); rc != 0) {
    return make_error(Code::kNotFound, "cannot resolve " + server.host + ": " + ::gai_strerror(rc));
  }
  std::string last = "no address";
  for (addrinfo* a = found; a != nullptr; a = a->ai_next) {
    UniqueFd fd(::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
    if (!fd.valid()) continue;
    if (rcvbuf > 0) ::setsockopt(fd.get(), SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    const int one = 1;
    ::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    int rc = ::connect(fd.get(), a->ai_addr, a->ai_addrlen);
    if (rc != 0 && errno == EINPROGRESS) {
      pollfd p{fd.get(), POLLOUT, 0};
      rc = ::poll(&p, 1, static_cast<int>(timeout.count()));
      int err = 0;
      socklen_t len = sizeof err;
      if (rc == 1 && ::getsockopt(fd.get(), SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err == 0) {
        rc = 0;
      } else {
        errno = rc == 0 ? ETIMEDOUT : err;
        rc = -1;
      }
    }
    if (rc == 0) {
      ::freeaddrinfo(found);
      return fd;
    }
    last = std::strerror(errno);
  }
  ::freeaddrinfo(found);
  return make_error(Code::kIo, "cannot connect to the point stream at " + server.to_string() +
                                   ": " + last + " (is yawscand running with stream.enabled?)");
}

}  // namespace

core::Expected<StreamClient> StreamClient::connect(const ClientOptions& options) {
  auto fd = connect_tcp(options.server, options.timeout, options.receive_buffer_bytes);
  if (!fd) return tl::unexpected(fd.error());
  StreamClient c;
  c.fd_ = std::move(*fd);
  auto m = c.next(options.timeout);
  if (!m) return tl::unexpected(m.error());
  if (!*m) {
    return make_error(Code::kTimeout, "no hello from " + options.server.to_string() + " within " +
                                          std::to_string(options.timeout.count()) + " ms");
  }
  if (const auto* e = std::get_if<ErrorMsg>(&(*m)->message)) {
    return make_error(Code::kRefused,
                      options.server.to_string() + " refused: " + std::string(e->text));
  }
  const auto* h = std::get_if<Hello>(&(*m)->message);
  if (h == nullptr) {
    return make_error(Code::kParse, options.server.to_string() +
                                        " did not start with a hello (sent " +
                                        std::string(to_string((*m)->type)) + ")");
  }
  if (h->version_major != kVersionMajor) {
    return make_error(Code::kRefused, options.server.to_string() + " speaks stream protocol " +
                                          std::to_string(h->version_major) + ", this client " +
                                          std::to_string(kVersionMajor));
  }
  c.hello_ = *h;
  c.description_ = std::string(h->description);
  c.hello_.description = {};
  if (auto s = c.subscribe(options.subscribe); !s) return tl::unexpected(s.error());
  return c;
}

core::Expected<void> StreamClient::subscribe(const Subscribe& s) {
  std::vector<std::uint8_t> bytes;
  encode(bytes, s);
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd_.get(), bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
    } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd_.get(), POLLOUT, 0};
      ::poll(&p, 1, 1000);
    } else {
      return make_error(Code::kIo, std::string("send: ") + std::strerror(errno));
    }
  }
  return {};
}

core::Expected<std::optional<std::span<const std::uint8_t>>> StreamClient::read_message(
    std::chrono::milliseconds timeout) {
  const core::MonoTime deadline = mono_now() + timeout;
  std::uint8_t buf[64 * 1024];
  for (;;) {
    auto m = framer_.next();
    if (!m) return tl::unexpected(m.error());
    if (!m->empty()) return std::optional<std::span<const std::uint8_t>>(*m);
    const ssize_t n = ::recv(fd_.get(), buf, sizeof buf, 0);
    if (n > 0) {
      bytes_ += static_cast<std::uint64_t>(n);
      framer_.feed(std::span<const std::uint8_t>(buf, static_cast<std::size_t>(n)));
      continue;
    }
    if (n == 0) return make_error(Code::kIo, "the server closed the stream");
    if (errno == EINTR) continue;
    if (errno != EAGAIN) return make_error(Code::kIo, std::string("recv: ") + std::strerror(errno));
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - mono_now());
    if (left.count() <= 0) return std::optional<std::span<const std::uint8_t>>{};
    pollfd p{fd_.get(), POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count()) + 1) < 0 && errno != EINTR) {
      return make_error(Code::kIo, std::string("poll: ") + std::strerror(errno));
    }
  }
}

core::Expected<std::optional<Decoded>> StreamClient::next(std::chrono::milliseconds timeout) {
  auto m = read_message(timeout);
  if (!m) return tl::unexpected(m.error());
  if (!*m) return std::optional<Decoded>{};
  auto d = decode(**m);
  if (!d) return tl::unexpected(d.error());
  return std::optional<Decoded>(*d);
}

}  // namespace yawscan::drivers::stream
