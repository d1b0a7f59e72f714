// Control protocol: request parsing, line framing and the client call (see header).
#include "yawscan/daemon/control_protocol.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "yawscan/daemon/rt/clock.hpp"
#include "yawscan/drivers/unique_fd.hpp"

namespace yawscan::daemon {

using core::ErrorCode;

core::Expected<nlohmann::json> parse_control_request(std::string_view line) {
  nlohmann::json j = nlohmann::json::parse(line.begin(), line.end(), nullptr, false);
  if (j.is_discarded()) return core::make_error(ErrorCode::kParse, "request is not valid JSON");
  if (!j.is_object()) return core::make_error(ErrorCode::kParse, "request must be a JSON object");
  auto cmd = j.find("cmd");
  if (cmd == j.end() || !cmd->is_string()) {
    return core::make_error(ErrorCode::kParse, "request needs a string \"cmd\"");
  }
  return j;
}

nlohmann::json control_error(const std::string& message) {
  return nlohmann::json{{"ok", false}, {"error", message}};
}

bool LineFramer::feed(std::string_view bytes) {
  buffer_.append(bytes);
  const std::size_t newline = buffer_.find('\n');
  const std::size_t pending = newline == std::string::npos ? buffer_.size() : newline;
  return pending <= kMaxControlLine;
}

bool LineFramer::next(std::string& line) {
  const std::size_t newline = buffer_.find('\n');
  if (newline == std::string::npos) return false;
  line.assign(buffer_, 0, newline);
  buffer_.erase(0, newline + 1);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

namespace {

core::Expected<drivers::UniqueFd> connect_unix(const std::string& path) {
  sockaddr_un addr{};
  if (path.size() >= sizeof addr.sun_path) {
    return core::make_error(ErrorCode::kInvalidArgument, "socket path too long: " + path);
  }
  drivers::UniqueFd fd(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!fd.valid())
    return core::make_error(ErrorCode::kIo, std::string("socket: ") + std::strerror(errno));
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  if (::connect(fd.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    const ErrorCode code = (err == ENOENT || err == ECONNREFUSED) ? ErrorCode::kNotFound
                           : (err == EACCES || err == EPERM)      ? ErrorCode::kPermission
                                                                  : ErrorCode::kIo;
    std::string hint = code == ErrorCode::kNotFound ? " (is yawscand running?)"
                       : code == ErrorCode::kPermission
                           ? " (the socket's mode and group decide who may use it)"
                           : "";
    return core::make_error(code, "cannot connect to " + path + ": " + std::strerror(err) + hint);
  }
  return fd;
}

}  // namespace

core::Expected<nlohmann::json> control_call(const std::string& socket_path,
                                            const nlohmann::json& request,
                                            std::chrono::milliseconds timeout) {
  auto fd = connect_unix(socket_path);
  if (!fd) return tl::unexpected(fd.error());
  const std::string line = request.dump() + "\n";
  if (::send(fd->get(), line.data(), line.size(), MSG_NOSIGNAL) !=
      static_cast<ssize_t>(line.size())) {
    return core::make_error(ErrorCode::kIo, std::string("send: ") + std::strerror(errno));
  }
  const core::MonoTime deadline = mono_now() + timeout;
  LineFramer framer;
  std::string reply;
  char buf[4096];
  while (!framer.next(reply)) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - mono_now());
    if (left.count() <= 0) {
      return core::make_error(ErrorCode::kTimeout, "no reply from " + socket_path + " within " +
                                                       std::to_string(timeout.count()) + " ms");
    }
    pollfd p{fd->get(), POLLIN, 0};
    const int rc = ::poll(&p, 1, static_cast<int>(left.count()));
    if (rc < 0 && errno == EINTR) continue;
    if (rc <= 0) continue;
    const ssize_t n = ::recv(fd->get(), buf, sizeof buf, 0);
    if (n == 0) return core::make_error(ErrorCode::kIo, "the daemon closed the connection");
    if (n < 0) {
      if (errno == EINTR) continue;
      return core::make_error(ErrorCode::kIo, std::string("recv: ") + std::strerror(errno));
    }
    if (!framer.feed(std::string_view(buf, static_cast<std::size_t>(n)))) {
      return core::make_error(ErrorCode::kParse, "reply line too long");
    }
  }
  nlohmann::json j = nlohmann::json::parse(reply, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    return core::make_error(ErrorCode::kParse, "reply is not a JSON object");
  return j;
}

}  // namespace yawscan::daemon
