// What the kernel tests share: whether they run inside the kernel-HIL VM (tests/kernel/run.sh
// sets YAWSCAN_KERNEL_HIL=1 there), and a shell for the ip/configfs set-up they do themselves.
#pragma once

#include <cstdlib>
#include <string>

namespace yawscan::test {

inline constexpr const char* kNotInVm =
    "needs vcan0 and gpio-sim: run inside the kernel-HIL VM (tests/kernel/run.sh BUILD_DIR)";

inline bool kernel_hil() {
  const char* v = std::getenv("YAWSCAN_KERNEL_HIL");
  return v != nullptr && std::string(v) == "1";
}

// The CAN interface the SocketCAN tests use: vcan0 in the VM, YAWSCAN_CAN_INTERFACE elsewhere
// (a real can0 with its local echo on; the vanished-interface test always makes its own vcan1).
inline std::string can_interface() {
  const char* v = std::getenv("YAWSCAN_CAN_INTERFACE");
  return v != nullptr && *v != '\0' ? std::string(v) : std::string("vcan0");
}

inline int run_shell(const std::string& command) {
  const int rc = std::system(command.c_str());  // NOLINT(cert-env33-c): test set-up only
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace yawscan::test
