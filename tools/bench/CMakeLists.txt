# Benchmark drivers (whole-run tools; Google Benchmark code is under tests/bench).
add_executable(yawscan-jitter jitter.cpp)
target_link_libraries(yawscan-jitter PRIVATE yawscan_daemon CLI11::CLI11)
yawscan_target_options(yawscan-jitter)

# Point-stream load: many clients (keeping up, slow, stalled, churning) against one server.
add_executable(yawscan-stream-load stream_load.cpp)
target_link_libraries(yawscan-stream-load PRIVATE yawscan_drivers yawscan_core
  nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads)
yawscan_target_options(yawscan-stream-load)
