// The SocketCAN backend of CanBus (see can_bus.hpp). Kernel timestamps arrive on CLOCK_REALTIME
// (SO_TIMESTAMPNS); each receive batch maps them to CLOCK_MONOTONIC with the offset between the
// two clocks read at that moment, so a clock step (NTP) moves at most the frames of one batch.
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "yawscan/drivers/can/can_bus.hpp"
#include "yawscan/drivers/unique_fd.hpp"

namespace yawscan::drivers::can {

namespace {

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  ::clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

tl::unexpected<core::Error> sys_error(const std::string& what) {
  const int err = errno;
  core::ErrorCode code = core::ErrorCode::kIo;
  std::string hint;
  if (err == EAFNOSUPPORT) {
    code = core::ErrorCode::kUnavailable;
    hint = " (this kernel has no SocketCAN; use can.backend: user with the simulator)";
  } else if (err == ENODEV) {
    code = core::ErrorCode::kNotFound;
    hint = " (no such interface; check `ip link` and can.interface)";
  } else if (err == EPERM || err == EACCES) {
    code = core::ErrorCode::kPermission;
  }
  return core::make_error(code, what + ": " + std::strerror(err) + hint);
}

class SocketCanBus final : public CanBus {
 public:
  SocketCanBus(UniqueFd fd, std::string interface)
      : fd_(std::move(fd)), describe_("socketcan " + interface) {
    iov_.iov_base = &frame_;
    iov_.iov_len = sizeof frame_;
  }

  int fd() const override { return fd_.get(); }
  const std::string& describe() const override { return describe_; }

  ReceiveResult receive(std::span<CanRx> out) override {
    ReceiveResult r;
    const std::int64_t realtime_minus_mono = clock_ns(CLOCK_REALTIME) - clock_ns(CLOCK_MONOTONIC);
    while (r.count < out.size()) {
      msghdr msg{};
      msg.msg_iov = &iov_;
      msg.msg_iovlen = 1;
      msg.msg_control = control_;
      msg.msg_controllen = sizeof control_;
      const ssize_t n = ::recvmsg(fd_.get(), &msg, MSG_DONTWAIT);
      if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) r.error = errno;
        break;
      }
      if (n != static_cast<ssize_t>(sizeof frame_)) continue;  // CAN FD frames are not ours
      std::int64_t stamp_ns = 0;
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level != SOL_SOCKET) continue;
        if (c->cmsg_type == SO_TIMESTAMPNS) {
          timespec ts{};
          std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
          stamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec -
                     realtime_minus_mono;
        } else if (c->cmsg_type == SO_RXQ_OVFL) {
          std::uint32_t dropped = 0;  // the kernel's running count for this socket
          std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
          stats_.overflow_drops.store(dropped, std::memory_order_relaxed);
        }
      }
      if (frame_.can_id & CAN_ERR_FLAG) {
        count_error_frame(frame_);
        continue;
      }
      if (stamp_ns == 0) stamp_ns = clock_ns(CLOCK_MONOTONIC);
      out[r.count].frame = frame_;
      out[r.count].time = core::mono_from_ns(stamp_ns);
      ++r.count;
    }
    stats_.received.fetch_add(r.count, std::memory_order_relaxed);
    return r;
  }

  core::Expected<void> send(const can_frame& frame) override {
    const ssize_t n = ::send(fd_.get(), &frame, sizeof frame, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n != static_cast<ssize_t>(sizeof frame)) {
      stats_.send_failed.fetch_add(1, std::memory_order_relaxed);
      return sys_error(describe_ + ": send");
    }
    stats_.sent.fetch_add(1, std::memory_order_relaxed);
    return {};
  }

 private:
  UniqueFd fd_;
  std::string describe_;
  can_frame frame_{};
  iovec iov_{};
  alignas(cmsghdr) char control_[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t)) +
                                 64]{};
};

}  // namespace

core::Expected<std::unique_ptr<CanBus>> open_socketcan(const std::string& interface,
                                                       std::vector<CanFilter> filters) {
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    return core::make_error(core::ErrorCode::kInvalidArgument,
                            "CAN interface name '" + interface + "' is empty or too long");
  }
  UniqueFd fd(::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC | SOCK_NONBLOCK, CAN_RAW));
  if (!fd.valid()) return sys_error("socket(AF_CAN)");
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface.c_str(), interface.size() + 1);
  if (::ioctl(fd.get(), SIOCGIFINDEX, &ifr) != 0) return sys_error("CAN interface " + interface);

  std::vector<can_filter> kernel;
  for (const CanFilter& f : filters) kernel.push_back({make_id(f.id), f.mask | CAN_EFF_FLAG});
  if (!kernel.empty() &&
      ::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_FILTER, kernel.data(),
                   static_cast<socklen_t>(kernel.size() * sizeof(can_filter))) != 0) {
    return sys_error("CAN_RAW_FILTER on " + interface);
  }
  const can_err_mask_t errors = CAN_ERR_MASK;  // every error class, counted and reported
  if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors) != 0) {
    return sys_error("CAN_RAW_ERR_FILTER on " + interface);
  }
  const int on = 1;
  if (::setsockopt(fd.get(), SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0) {
    return sys_error("SO_TIMESTAMPNS on " + interface);
  }
  if (::setsockopt(fd.get(), SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) != 0) {
    return sys_error("SO_RXQ_OVFL on " + interface);
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    return sys_error("bind CAN " + interface);
  }
  return std::make_unique<SocketCanBus>(std::move(fd), interface);
}

}  // namespace yawscan::drivers::can
