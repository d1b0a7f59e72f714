// UniqueFd (see header).
#include "yawscan/drivers/unique_fd.hpp"

#include <unistd.h>

namespace yawscan::drivers {

void UniqueFd::reset(int fd) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
}

}  // namespace yawscan::drivers
