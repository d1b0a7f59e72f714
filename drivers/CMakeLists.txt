# yawscan_drivers: device codecs (pure) and transports (fds, files, serial, CAN, Modbus, GPIO).
yawscan_library(yawscan_drivers
  SOURCES src/unique_fd.cpp src/file_io.cpp
    src/lms/lms_frame.cpp src/lms/lms_framer.cpp src/lms/lms_messages.cpp
    src/lms/lms_host.cpp src/lms/lms_timestamps.cpp src/serial_port.cpp src/serial_termios2.cpp
  PUBLIC_DEPS yawscan_core)
