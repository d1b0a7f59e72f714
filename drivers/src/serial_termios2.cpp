// termios2 (BOTHER) baud rates. Kept apart: <asm/termbits.h> cannot share a translation unit
// with <termios.h>.
#include <asm/termbits.h>
#include <sys/ioctl.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "yawscan/drivers/serial_port.hpp"

namespace yawscan::drivers::termios2_io {

core::Expected<void> set_any_baud(int fd, std::uint32_t baud) {
  struct termios2 t {};
  if (::ioctl(fd, TCGETS2, &t) != 0) {
    return core::make_error(core::ErrorCode::kIo, std::string("TCGETS2: ") + std::strerror(errno));
  }
  t.c_cflag &= ~static_cast<tcflag_t>(CBAUD | (CBAUD << IBSHIFT));
  t.c_cflag |= BOTHER | (BOTHER << IBSHIFT);
  t.c_ispeed = baud;
  t.c_ospeed = baud;
  if (::ioctl(fd, TCSETS2, &t) != 0) {
    return core::make_error(core::ErrorCode::kRefused,
                            std::string("TCSETS2 BOTHER: ") + std::strerror(errno));
  }
  struct termios2 check {};
  if (::ioctl(fd, TCGETS2, &check) != 0 || check.c_ospeed != baud) {
    return core::make_error(core::ErrorCode::kRefused, "the serial driver did not take " +
                                                           std::to_string(baud) + " baud (BOTHER)");
  }
  return {};
}

core::Expected<std::uint32_t> get_baud(int fd) {
  struct termios2 t {};
  if (::ioctl(fd, TCGETS2, &t) != 0) {
    return core::make_error(core::ErrorCode::kIo, std::string("TCGETS2: ") + std::strerror(errno));
  }
  return static_cast<std::uint32_t>(t.c_ospeed);
}

}  // namespace yawscan::drivers::termios2_io
