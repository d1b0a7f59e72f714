# yawscan_daemon: the pipeline threads, real-time toolkit (rt/), control socket, systemd
# notify and the Daemon; yawscand is its executable.
yawscan_library(yawscan_daemon
  SOURCES
    src/rt/doorbell.cpp src/rt/log_drain.cpp src/rt/periodic_loop.cpp src/rt/rt_thread.cpp src/rt/thread_setup.cpp
    src/control_protocol.cpp src/control_server.cpp src/daemon.cpp src/heartbeat_monitor.cpp
    src/lms_link.cpp src/logging.cpp src/notifier.cpp src/gpio_link.cpp
    src/can_link.cpp src/drive_tracker.cpp src/assembler.cpp src/scanner_setup.cpp
    src/cloud_pool.cpp src/cloud_writer.cpp src/session_format.cpp src/session_recorder.cpp
    src/session_replay.cpp src/stream_server.cpp src/stream_fanout.cpp src/rt/event_bell.cpp
    src/servo_link.cpp
    src/control_commands.cpp src/control_requests.cpp src/counters.cpp
    src/map_builder.cpp src/mapper.cpp
  PUBLIC_DEPS yawscan_core yawscan_drivers yawscan_config readerwriterqueue nlohmann_json::nlohmann_json
              spdlog::spdlog Threads::Threads
  PRIVATE_DEPS PkgConfig::SYSTEMD yaml-cpp)
target_compile_definitions(yawscan_daemon PRIVATE YAWSCAN_VERSION="${PROJECT_VERSION}")
# Most of the daemon's sources reach nlohmann/json and spdlog through its headers: parsed once.
target_precompile_headers(yawscan_daemon PRIVATE <nlohmann/json.hpp> <spdlog/spdlog.h>)

add_executable(yawscand src/main.cpp)
target_link_libraries(yawscand PRIVATE yawscan_daemon CLI11::CLI11)
yawscan_target_options(yawscand)
install(TARGETS yawscand RUNTIME DESTINATION bin)
