# yawscan_drivers: device codecs (pure) and transports (fds, files, serial, CAN, Modbus, GPIO).
yawscan_library(yawscan_drivers
  SOURCES src/unique_fd.cpp src/file_io.cpp
  PUBLIC_DEPS yawscan_core)
