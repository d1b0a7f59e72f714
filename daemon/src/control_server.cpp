// ControlServer (see header).
#include "yawscan/daemon/control_server.hpp"

#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <spdlog/spdlog.h>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

#include "yawscan/daemon/control_protocol.hpp"
#include "yawscan/daemon/rt/thread_setup.hpp"

namespace yawscan::daemon {

using core::ErrorCode;
using drivers::UniqueFd;

namespace {

tl::unexpected<core::Error> sys_error(const std::string& what) {
  const int err = errno;
  const ErrorCode code = (err == EACCES || err == EPERM) ? ErrorCode::kPermission : ErrorCode::kIo;
  return core::make_error(code, what + ": " + std::strerror(err));
}

bool someone_listens(const sockaddr_un& addr) {
  UniqueFd probe(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
  return probe.valid() &&
         ::connect(probe.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
}

}  // namespace

core::Expected<std::unique_ptr<ControlServer>> ControlServer::open(Options options,
                                                                   Handler handler) {
  sockaddr_un addr{};
  if (options.path.size() >= sizeof addr.sun_path) {
    return core::make_error(ErrorCode::kInvalidArgument,
                            "control socket path too long: " + options.path);
  }
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, options.path.c_str(), options.path.size() + 1);

  std::error_code ec;
  const auto dir = std::filesystem::path(options.path).parent_path();
  std::filesystem::create_directories(dir, ec);
  if (ec)
    return core::make_error(ErrorCode::kIo, "cannot create " + dir.string() + ": " + ec.message());

  struct stat st {};
  if (::lstat(options.path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      return core::make_error(ErrorCode::kRefused, options.path + " exists and is not a socket");
    }
    if (someone_listens(addr)) {
      return core::make_error(ErrorCode::kRefused,
                              "another yawscand already answers on " + options.path);
    }
    ::unlink(options.path.c_str());  // stale, left by a process that died
  }

  UniqueFd fd(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!fd.valid()) return sys_error("socket");
  // Create the socket file with no access, then open it up to exactly the configured mode.
  const mode_t old_umask = ::umask(0777);
  const int bound = ::bind(fd.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  ::umask(old_umask);
  if (bound != 0) return sys_error("bind " + options.path);
  if (!options.group.empty()) {
    const group* g = ::getgrnam(options.group.c_str());
    if (g == nullptr) {
      ::unlink(options.path.c_str());
      return core::make_error(ErrorCode::kNotFound,
                              "control socket group '" + options.group + "' does not exist");
    }
    if (::chown(options.path.c_str(), static_cast<uid_t>(-1), g->gr_gid) != 0) {
      auto e = sys_error("chown " + options.path);
      ::unlink(options.path.c_str());
      return e;
    }
  }
  if (::chmod(options.path.c_str(), static_cast<mode_t>(options.mode)) != 0 ||
      ::listen(fd.get(), 16) != 0) {
    auto e = sys_error("listen on " + options.path);
    ::unlink(options.path.c_str());
    return e;
  }
  UniqueFd wake(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK));
  if (!wake.valid()) return sys_error("eventfd");
  return std::unique_ptr<ControlServer>(
      new ControlServer(std::move(options), std::move(handler), std::move(fd), std::move(wake)));
}

ControlServer::ControlServer(Options options, Handler handler, UniqueFd listen_fd, UniqueFd wake_fd)
    : options_(std::move(options)),
      handler_(std::move(handler)),
      listen_fd_(std::move(listen_fd)),
      wake_fd_(std::move(wake_fd)) {}

ControlServer::~ControlServer() {
  stop();
  listen_fd_.reset();
  ::unlink(options_.path.c_str());
}

void ControlServer::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    (void)set_thread_name("control");
    run();
  });
}

void ControlServer::stop() {
  if (!running_.exchange(false)) return;
  const std::uint64_t one = 1;
  [[maybe_unused]] ssize_t n = ::write(wake_fd_.get(), &one, sizeof one);
  if (thread_.joinable()) thread_.join();
}

void ControlServer::run() {
  struct Client {
    UniqueFd fd;
    LineFramer framer;
    std::string out;  // reply bytes not yet sent
  };
  std::vector<Client> clients;
  std::vector<pollfd> fds;
  char buf[4096];
  while (running_.load(std::memory_order_acquire)) {
    fds.clear();
    fds.push_back({wake_fd_.get(), POLLIN, 0});
    fds.push_back({listen_fd_.get(),
                   static_cast<short>(clients.size() < options_.max_clients ? POLLIN : 0), 0});
    for (const auto& c : clients) {
      fds.push_back({c.fd.get(), static_cast<short>(POLLIN | (c.out.empty() ? 0 : POLLOUT)), 0});
    }
    if (::poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      spdlog::error("control socket: poll: {}", std::strerror(errno));
      return;
    }
    if (fds[0].revents != 0) break;
    for (std::size_t i = 0; i < clients.size(); ++i) {
      Client& c = clients[i];
      const short ev = fds[i + 2].revents;
      bool close_it = (ev & (POLLERR | POLLNVAL)) != 0;
      if (!close_it && (ev & (POLLIN | POLLHUP))) {
        const ssize_t n = ::recv(c.fd.get(), buf, sizeof buf, 0);
        if (n > 0) {
          if (!c.framer.feed(std::string_view(buf, static_cast<std::size_t>(n)))) {
            c.out += control_error("request line longer than 64 KiB").dump() + "\n";
            close_it = true;  // after a best-effort reply below
          }
          std::string line;
          while (!close_it && c.framer.next(line)) {
            auto request = parse_control_request(line);
            nlohmann::json reply =
                request ? handler_(*request) : control_error(request.error().message);
            c.out += reply.dump() + "\n";
          }
        } else if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
          close_it = true;
        }
      }
      if (!c.out.empty()) {
        const ssize_t n = ::send(c.fd.get(), c.out.data(), c.out.size(), MSG_NOSIGNAL);
        if (n > 0)
          c.out.erase(0, static_cast<std::size_t>(n));
        else if (n < 0 && errno != EAGAIN && errno != EINTR)
          close_it = true;
      }
      if (close_it) {
        clients.erase(clients.begin() + static_cast<std::ptrdiff_t>(i));
        fds.erase(fds.begin() + static_cast<std::ptrdiff_t>(i) + 2);
        --i;
      }
    }
    // Accept last: fds[] describes only the clients that were polled.
    if (fds[1].revents & POLLIN) {
      UniqueFd c(::accept4(listen_fd_.get(), nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK));
      if (c.valid()) clients.push_back(Client{std::move(c), {}, {}});
    }
  }
}

}  // namespace yawscan::daemon
