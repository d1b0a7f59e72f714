// The user-space backend of CanBus (see can_bus.hpp, user_can_wire.hpp): a node on the
// simulator's hub. Filters are applied here exactly as CAN_RAW_FILTER would in the kernel.
#include <sys/socket.h>

#include <array>
#include <cerrno>
#include <cstring>

#include "yawscan/drivers/can/can_bus.hpp"
#include "yawscan/drivers/can/user_can_wire.hpp"
#include "yawscan/drivers/local_socket.hpp"

namespace yawscan::drivers::can {

namespace {

class UserCanBus final : public CanBus {
 public:
  UserCanBus(UniqueFd fd, const std::string& bus, std::vector<CanFilter> filters)
      : fd_(std::move(fd)), describe_("user bus " + bus), filters_(std::move(filters)) {}

  int fd() const override { return fd_.get(); }
  const std::string& describe() const override { return describe_; }

  ReceiveResult receive(std::span<CanRx> out) override {
    ReceiveResult r;
    while (r.count < out.size()) {
      const ssize_t n = ::recv(fd_.get(), buf_.data(), buf_.size(), MSG_DONTWAIT);
      if (n == 0) {
        r.error = ECONNRESET;  // the hub is gone
        break;
      }
      if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) r.error = errno;
        break;
      }
      const auto rx = unpack_user_can({buf_.data(), static_cast<std::size_t>(n)});
      if (!rx) continue;
      if (rx->frame.can_id & CAN_ERR_FLAG) {
        count_error_frame(rx->frame);
        continue;
      }
      if (!matches(filters_, rx->frame)) continue;
      out[r.count++] = *rx;
    }
    stats_.received.fetch_add(r.count, std::memory_order_relaxed);
    return r;
  }

  core::Expected<void> send(const can_frame& frame) override {
    const UserCanMessage m = pack_user_can(frame, core::MonoTime{});
    const ssize_t n = ::send(fd_.get(), m.data(), m.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n != static_cast<ssize_t>(m.size())) {
      stats_.send_failed.fetch_add(1, std::memory_order_relaxed);
      return core::make_error(core::ErrorCode::kIo,
                              describe_ + ": send: " + std::strerror(n < 0 ? errno : EMSGSIZE));
    }
    stats_.sent.fetch_add(1, std::memory_order_relaxed);
    return {};
  }

 private:
  UniqueFd fd_;
  std::string describe_;
  std::vector<CanFilter> filters_;
  std::array<std::uint8_t, 64> buf_{};
};

}  // namespace

core::Expected<std::unique_ptr<CanBus>> open_user_can(const std::string& bus,
                                                      std::vector<CanFilter> filters) {
  auto fd = connect_local(user_can_address(bus));
  if (!fd) {
    return core::make_error(
        fd.error().code,
        "user-space CAN bus '" + bus + "': " + fd.error().message + " (is the simulator running?)");
  }
  return std::make_unique<UserCanBus>(std::move(*fd), bus, std::move(filters));
}

}  // namespace yawscan::drivers::can
