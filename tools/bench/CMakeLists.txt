# Benchmark drivers (whole-run tools; Google Benchmark code is under tests/bench).
add_executable(yawscan-jitter jitter.cpp)
target_link_libraries(yawscan-jitter PRIVATE yawscan_daemon CLI11::CLI11)
yawscan_target_options(yawscan-jitter)
