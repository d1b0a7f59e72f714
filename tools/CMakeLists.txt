# Command-line tools: yawscanctl (configuration and control) and benchmark drivers.
add_executable(yawscanctl
  yawscanctl/main.cpp yawscanctl/config_commands.cpp yawscanctl/status_command.cpp
  yawscanctl/lms_commands.cpp yawscanctl/drive_commands.cpp
  yawscanctl/base_commands.cpp yawscanctl/demo_command.cpp yawscanctl/replay_command.cpp
  yawscanctl/child_process.cpp yawscanctl/daemon_call.cpp yawscanctl/eval_command.cpp
  yawscanctl/scan_commands.cpp yawscanctl/stream_common.cpp yawscanctl/record_command.cpp
  yawscanctl/stream_command.cpp yawscanctl/map2d_command.cpp yawscanctl/register_command.cpp
  yawscanctl/eval_reconstruct_command.cpp)
target_link_libraries(yawscanctl PRIVATE yawscan_daemon yawscan_config yawscan_drivers yawscan_eval
  CLI11::CLI11)
yawscan_target_options(yawscanctl)
# CLI11 2.1 and nlohmann/json are header-only and slow to parse: once per build, not per command.
target_precompile_headers(yawscanctl PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> ${YAWSCAN_PCH_HEADERS})
install(TARGETS yawscanctl RUNTIME DESTINATION bin)

add_subdirectory(bench)
add_subdirectory(sim)
add_subdirectory(eval)
