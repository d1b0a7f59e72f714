// SerialPort (see header).
#include "yawscan/drivers/serial_port.hpp"

#include <fcntl.h>
#include <linux/serial.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "yawscan/drivers/file_io.hpp"

namespace yawscan::drivers {

using core::ErrorCode;

namespace {

speed_t standard_speed(std::uint32_t baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    default:
      return 0;
  }
}

tl::unexpected<core::Error> io_error(const std::string& what, const std::string& path) {
  const int err = errno;
  const ErrorCode code = (err == EIO || err == ENXIO || err == ENODEV) ? ErrorCode::kUnavailable
                         : err == ENOENT                               ? ErrorCode::kNotFound
                         : (err == EACCES || err == EPERM)             ? ErrorCode::kPermission
                                                                       : ErrorCode::kIo;
  return core::make_error(code, errno_message(what, path, err));
}

// The legacy route to a non-standard baud: B38400 re-mapped by the UART's custom divisor.
core::Expected<void> set_custom_divisor(int fd, std::uint32_t baud) {
  serial_struct ss{};
  if (::ioctl(fd, TIOCGSERIAL, &ss) != 0 || ss.baud_base <= 0) {
    return core::make_error(ErrorCode::kRefused, "TIOCGSERIAL not supported");
  }
  const int divisor = ss.baud_base / static_cast<int>(baud);
  if (divisor <= 0 || ss.baud_base / divisor != static_cast<int>(baud)) {
    return core::make_error(ErrorCode::kRefused, "baud_base " + std::to_string(ss.baud_base) +
                                                     " has no exact divisor for " +
                                                     std::to_string(baud));
  }
  ss.flags =
      static_cast<int>((static_cast<unsigned>(ss.flags) & ~static_cast<unsigned>(ASYNC_SPD_MASK)) |
                       static_cast<unsigned>(ASYNC_SPD_CUST));
  ss.custom_divisor = divisor;
  if (::ioctl(fd, TIOCSSERIAL, &ss) != 0)
    return core::make_error(ErrorCode::kRefused, "TIOCSSERIAL refused");
  termios t{};
  ::tcgetattr(fd, &t);
  ::cfsetispeed(&t, B38400);
  ::cfsetospeed(&t, B38400);
  if (::tcsetattr(fd, TCSANOW, &t) != 0)
    return core::make_error(ErrorCode::kRefused, "tcsetattr B38400");
  return {};
}

}  // namespace

core::Expected<SerialPort> SerialPort::open(const std::string& path, std::uint32_t baud) {
  UniqueFd fd(::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (!fd.valid()) return io_error("cannot open", path);
  termios t{};
  if (::tcgetattr(fd.get(), &t) != 0) return io_error("not a terminal:", path);
  ::cfmakeraw(&t);  // 8 data bits, no parity, no echo, no translation
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS | PARENB);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  // VMIN 1 with O_NONBLOCK: no data is EAGAIN, and a read of 0 bytes means the line hung up
  // (with VMIN 0 the two would look alike).
  t.c_cc[VMIN] = 1;
  t.c_cc[VTIME] = 0;
  if (::tcsetattr(fd.get(), TCSANOW, &t) != 0) return io_error("cannot configure", path);
  SerialPort port(std::move(fd), path);
  // Low latency: ask the driver not to batch received bytes (FTDI and 8250 honour it).
  serial_struct ss{};
  if (::ioctl(port.fd(), TIOCGSERIAL, &ss) == 0) {
    ss.flags = static_cast<int>(static_cast<unsigned>(ss.flags) |
                                static_cast<unsigned>(ASYNC_LOW_LATENCY));
    port.low_latency_ = ::ioctl(port.fd(), TIOCSSERIAL, &ss) == 0;
  }
  if (auto ok = port.set_baud(baud); !ok) return tl::unexpected(ok.error());
  ::tcflush(port.fd(), TCIOFLUSH);
  return port;
}

core::Expected<void> SerialPort::set_baud(std::uint32_t baud) {
  const speed_t speed = standard_speed(baud);
  if (speed != 0) {
    termios t{};
    if (::tcgetattr(fd(), &t) != 0) return io_error("tcgetattr", path_);
    ::cfsetispeed(&t, speed);
    ::cfsetospeed(&t, speed);
    if (::tcsetattr(fd(), TCSADRAIN, &t) == 0) {
      baud_ = baud;
      return {};
    }
  }
  // Not a termios speed, or refused as one: termios2, then the custom divisor.
  auto any = termios2_io::set_any_baud(fd(), baud);
  if (any) {
    baud_ = baud;
    return {};
  }
  auto divisor = set_custom_divisor(fd(), baud);
  if (divisor) {
    baud_ = baud;
    return {};
  }
  return core::make_error(ErrorCode::kRefused, path_ + " cannot run at " + std::to_string(baud) +
                                                   " baud: " + any.error().message +
                                                   "; custom divisor: " + divisor.error().message);
}

core::Expected<std::size_t> SerialPort::read_some(std::span<std::uint8_t> buffer,
                                                  std::chrono::milliseconds timeout) {
  pollfd p{fd(), POLLIN, 0};
  const int rc = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (rc < 0) {
    if (errno == EINTR) return std::size_t{0};
    return io_error("poll", path_);
  }
  if (rc == 0) return std::size_t{0};
  if (p.revents & (POLLERR | POLLNVAL)) {
    return core::make_error(ErrorCode::kUnavailable, path_ + ": device error (unplugged?)");
  }
  const ssize_t n = ::read(fd(), buffer.data(), buffer.size());
  if (n > 0) return static_cast<std::size_t>(n);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return std::size_t{0};
  if (n == 0 || (p.revents & POLLHUP)) {
    return core::make_error(ErrorCode::kUnavailable, path_ + ": hung up (unplugged?)");
  }
  return io_error("read", path_);
}

core::Expected<void> SerialPort::write_all(std::span<const std::uint8_t> bytes,
                                           std::chrono::milliseconds timeout) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd(), bytes.data(), bytes.size());
    if (n > 0) {
      bytes = bytes.subspan(static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) return io_error("write", path_);
    pollfd p{fd(), POLLOUT, 0};
    const int rc = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (rc == 0) return core::make_error(ErrorCode::kTimeout, path_ + ": write timed out");
    if (rc > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL))) {
      return core::make_error(ErrorCode::kUnavailable, path_ + ": hung up during write");
    }
  }
  return {};
}

void SerialPort::discard_input() { ::tcflush(fd(), TCIFLUSH); }
void SerialPort::drain_output() { ::tcdrain(fd()); }

}  // namespace yawscan::drivers
