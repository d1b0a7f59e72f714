// The user-space backend of GpioChip: a client of the simulator's chip over a local
// SOCK_SEQPACKET socket (docs/protocols.md "GPIO lines").
#include <poll.h>
#include <sys/socket.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <vector>

#include "yawscan/drivers/gpio/gpio_chip.hpp"
#include "yawscan/drivers/local_socket.hpp"

namespace yawscan::drivers::gpio {

using core::ErrorCode;
using Clock = std::chrono::steady_clock;

namespace {

class UserGpioChip final : public GpioChip {
 public:
  UserGpioChip(UniqueFd sock, std::string chip, std::chrono::milliseconds timeout)
      : sock_(std::move(sock)), name_(std::move(chip)), timeout_(timeout) {}

  core::Expected<void> hello(const std::string& consumer) {
    if (auto ok = send(Hello{kProtocolVersion, consumer}); !ok) return ok;
    core::Expected<void> result = core::make_error(ErrorCode::kTimeout, "");
    auto ok = await([&](const Message& m) {
      if (const auto* info = std::get_if<ChipInfo>(&m)) {
        if (info->version != kProtocolVersion) {
          result = core::make_error(ErrorCode::kRefused,
                                    "user-space GPIO chip '" + name_ + "' speaks protocol " +
                                        std::to_string(info->version) + ", this host " +
                                        std::to_string(kProtocolVersion));
        } else {
          result = {};
        }
        return true;
      }
      if (const auto* err = std::get_if<RequestError>(&m)) {
        result = core::make_error(
            ErrorCode::kRefused,
            "user-space GPIO chip '" + name_ + "' refused the session: " + std::string(err->text));
        return true;
      }
      return false;
    });
    if (!ok) return ok;
    return result;
  }

  const std::string& name() const override { return name_; }

  core::Expected<LineHandle> request_edges(const std::string& line, EdgeSelect edge) override {
    const auto handle = static_cast<LineHandle>(lines_.size());
    if (auto ok = send(RequestEdges{handle, edge, line}); !ok) return tl::unexpected(ok.error());
    if (auto ok = await_grant(handle, line); !ok) return tl::unexpected(ok.error());
    lines_.push_back(Line{line, false});
    return handle;
  }

  core::Expected<LineHandle> request_output(const std::string& line, bool initial) override {
    const auto handle = static_cast<LineHandle>(lines_.size());
    if (auto ok = send(RequestOutput{handle, initial, line}); !ok) {
      return tl::unexpected(ok.error());
    }
    if (auto ok = await_grant(handle, line); !ok) return tl::unexpected(ok.error());
    lines_.push_back(Line{line, true});
    return handle;
  }

  int fd() const override { return sock_.get(); }

  std::size_t read_edges(std::span<GpioEdge> out) override {
    std::size_t n = 0;
    // Edges that came in while a request waited for its reply go first.
    while (n < out.size() && early_next_ < early_.size()) out[n++] = early_[early_next_++];
    if (early_next_ == early_.size() && early_next_ != 0) {
      early_.clear();  // keeps its capacity: no allocation later
      early_next_ = 0;
    }
    while (n < out.size()) {
      const ssize_t got = ::recv(sock_.get(), rx_.data(), rx_.size(), MSG_DONTWAIT);
      if (got < 0) {
        if (errno != EAGAIN && errno != EINTR) lost_.store(true);
        break;
      }
      if (got == 0) {  // the chip's server is gone
        lost_.store(true);
        break;
      }
      EdgeEvent e;
      if (!decode_edge({rx_.data(), static_cast<std::size_t>(got)}, e) ||
          e.handle >= lines_.size() || lines_[e.handle].output) {
        continue;  // not an edge on a requested input: ignored
      }
      out[n++] = to_edge(e);
    }
    return n;
  }

  core::Expected<void> set_output(LineHandle handle, bool value) override {
    if (handle >= lines_.size() || !lines_[handle].output) {
      return core::make_error(ErrorCode::kInvalidArgument, "GPIO handle " + std::to_string(handle) +
                                                               " on chip '" + name_ +
                                                               "' is not a requested output");
    }
    return send(SetOutput{handle, value});
  }

  bool lost() const override { return lost_.load(); }

 private:
  struct Line {
    std::string name;
    bool output;
  };

  static GpioEdge to_edge(const EdgeEvent& e) {
    return GpioEdge{core::mono_from_ns(e.ts_ns), e.handle, e.rising, e.seq};
  }

  core::Expected<void> send(const Message& m) {
    std::array<std::uint8_t, kMaxMessage> buf{};
    const std::size_t len = encode(m, buf);
    if (len == 0) {
      return core::make_error(ErrorCode::kInvalidArgument,
                              "a GPIO line or consumer name for chip '" + name_ +
                                  "' is empty, longer than 63 characters or not printable ASCII");
    }
    if (::send(sock_.get(), buf.data(), len, MSG_DONTWAIT | MSG_NOSIGNAL) ==
        static_cast<ssize_t>(len)) {
      return {};
    }
    const int err = errno;
    if (err == EAGAIN || err == ENOBUFS) {
      return core::make_error(ErrorCode::kUnavailable,
                              "user-space GPIO chip '" + name_ + "' is not taking messages");
    }
    lost_.store(true);
    return core::make_error(ErrorCode::kIo,
                            "user-space GPIO chip '" + name_ + "': " + std::strerror(err));
  }

  // Reads messages until `done` accepts one or the timeout passes; edges meanwhile are kept.
  template <class Done>
  core::Expected<void> await(Done&& done) {
    const auto deadline = Clock::now() + timeout_;
    for (;;) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() < 0) {
        return core::make_error(ErrorCode::kTimeout, "user-space GPIO chip '" + name_ +
                                                         "' did not answer within " +
                                                         std::to_string(timeout_.count()) + " ms");
      }
      pollfd p{sock_.get(), POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count()) + 1) <= 0) continue;
      const ssize_t got = ::recv(sock_.get(), rx_.data(), rx_.size(), MSG_DONTWAIT);
      if (got < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      if (got <= 0) {
        lost_.store(true);
        return core::make_error(
            ErrorCode::kIo, "user-space GPIO chip '" + name_ + "' hung up (" +
                                (got == 0 ? std::string("closed") : std::strerror(errno)) + ")");
      }
      auto m = decode({rx_.data(), static_cast<std::size_t>(got)});
      if (!m) continue;
      if (const auto* e = std::get_if<EdgeEvent>(&*m)) {
        if (e->handle < lines_.size() && !lines_[e->handle].output) early_.push_back(to_edge(*e));
        continue;
      }
      if (done(*m)) return {};
    }
  }

  core::Expected<void> await_grant(LineHandle handle, const std::string& line) {
    core::Expected<void> result = {};
    auto ok = await([&](const Message& m) {
      if (const auto* grant = std::get_if<RequestOk>(&m); grant && grant->handle == handle) {
        return true;
      }
      if (const auto* err = std::get_if<RequestError>(&m); err && err->handle == handle) {
        const ErrorCode code = err->code == RequestErrorCode::kUnknownLine ? ErrorCode::kNotFound
                               : err->code == RequestErrorCode::kBusy      ? ErrorCode::kUnavailable
                                                                           : ErrorCode::kRefused;
        result = core::make_error(code, "GPIO line '" + line + "': " + std::string(err->text));
        return true;
      }
      return false;
    });
    if (!ok) return ok;
    return result;
  }

  UniqueFd sock_;
  std::string name_;
  std::chrono::milliseconds timeout_;
  std::vector<Line> lines_;  // indexed by handle
  std::vector<GpioEdge> early_;
  std::size_t early_next_ = 0;
  std::array<std::uint8_t, kMaxMessage + 1> rx_{};  // one more: an over-long message is refused
  std::atomic<bool> lost_{false};
};

}  // namespace

std::string user_chip_address(const std::string& chip) { return "yawscan/gpio/" + chip; }

core::Expected<std::unique_ptr<GpioChip>> open_user_gpio_chip(
    const std::string& chip, const std::string& consumer, std::chrono::milliseconds reply_timeout) {
  const std::string address = user_chip_address(chip);
  auto sock = connect_local(address);
  if (!sock) {
    if (sock.error().code == ErrorCode::kNotFound) {
      return core::make_error(ErrorCode::kNotFound,
                              "user-space GPIO chip '" + chip +
                                  "' is not served (nothing listens "
                                  "on @" +
                                  address +
                                  "): start the simulator, or set gpio.backend "
                                  "to gpiod for a kernel chip");
    }
    return tl::unexpected(sock.error());
  }
  auto c = std::make_unique<UserGpioChip>(std::move(*sock), chip, reply_timeout);
  if (auto ok = c->hello(consumer); !ok) return tl::unexpected(ok.error());
  return std::unique_ptr<GpioChip>(std::move(c));
}

}  // namespace yawscan::drivers::gpio
