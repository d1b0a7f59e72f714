# Cross toolchain for the robot's aarch64 processing box (Debian's g++-aarch64-linux-gnu).
# Header-only dependencies (Eigen, tl::expected) come from the build host's /usr/include;
# libraries only from the aarch64 sysroot. Tests run under qemu-user when it is installed.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
find_program(YAWSCAN_QEMU_AARCH64 qemu-aarch64)
if(YAWSCAN_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${YAWSCAN_QEMU_AARCH64} -L /usr/aarch64-linux-gnu)
endif()
