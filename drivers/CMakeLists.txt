# yawscan_drivers: device codecs (pure) and transports (fds, files, serial, CAN, Modbus, GPIO).
yawscan_library(yawscan_drivers
  SOURCES src/unique_fd.cpp src/file_io.cpp src/cloud_files.cpp
    src/lms/lms_frame.cpp src/lms/lms_framer.cpp src/lms/lms_messages.cpp
    src/lms/lms_host.cpp src/lms/lms_timestamps.cpp src/serial_port.cpp src/serial_termios2.cpp
    src/local_socket.cpp
    src/can/frames.cpp src/can/can_bus.cpp src/can/socketcan_bus.cpp src/can/user_can_bus.cpp
    src/modbus/servo_registers.cpp src/modbus/modbus_client.cpp
    src/gpio/gpio_messages.cpp src/gpio/gpiod_chip.cpp src/gpio/user_gpio_chip.cpp
    src/stream/stream_messages.cpp src/stream/stream_client.cpp
    src/stream/stream_description.cpp src/stream/stream_meter.cpp src/stream/stream_recorder.cpp
    src/map2d/carmen_log.cpp src/map2d/line_map_files.cpp src/png_image.cpp
  PUBLIC_DEPS yawscan_core
  PRIVATE_DEPS PkgConfig::MODBUS PkgConfig::GPIOD nlohmann_json::nlohmann_json PNG::PNG ZLIB::ZLIB)
# With the common precompiled header g++ 12 reports -Warray-bounds and -Wstringop-overread false
# positives in libstdc++'s std::string moves inside tl::expected<..., core::Error> in these two (the
# locations lose their system-header status): they parse their headers themselves.
set_source_files_properties(src/lms/lms_host.cpp src/map2d/carmen_log.cpp
  PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
