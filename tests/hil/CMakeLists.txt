# Hardware-in-the-loop tests: the real binaries as processes, over real sockets and signals.
# Those driving yawscan-sim's world in real time (ray casting, the whole pipeline, scored against
# ground truth) take the lock `simulated_world`: two at once on 2 cores (under a sanitizer) load
# the machine so that the scans' timing and so their accuracy suffer.

# Child processes, notify sockets and condition waits (process.hpp), compiled once for all.
add_library(yawscan_hil_process STATIC process.cpp)
target_include_directories(yawscan_hil_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
yawscan_target_options(yawscan_hil_process)
yawscan_test(daemon_hil_tests
  SOURCES daemon_process_test.cpp register_command_test.cpp
          reconstruct_command_test.cpp
  LIBS yawscan_hil_process yawscan_drivers nlohmann_json::nlohmann_json LABEL hil)
add_dependencies(daemon_hil_tests yawscand)
yawscan_test_tools(daemon_hil_tests yawscanctl yawscan-sim-lms yawscan-sim-reconstruct)

yawscan_test(lms_hil_tests
  SOURCES lms_pty_test.cpp
  LIBS yawscan_hil_process yawscan_sim yawscan_drivers nlohmann_json::nlohmann_json LABEL hil)
yawscan_test_tools(lms_hil_tests yawscanctl)

yawscan_test(lms_host_drivers_tests
  SOURCES lms_host_drivers_test.cpp
  LIBS yawscan_hil_process yawscan_sim yawscan_drivers LABEL hil)

# The Modbus client and ServoLink against the simulated amplifier (TCP loopback, RTU on a pty).
yawscan_test(servo_hil_tests
  SOURCES servo_hil_test.cpp
  LIBS yawscan_hil_process yawscan_sim yawscan_daemon yawscan_drivers LABEL hil)
yawscan_test_tools(servo_hil_tests yawscanctl)

yawscan_test(gpio_hil_tests
  SOURCES gpio_link_test.cpp
  LIBS yawscan_hil_process yawscan_sim yawscan_daemon LABEL hil)

# The simulated robot runs in the test process at the drive's real 1 kHz frame rate: it takes the
# simulated_world lock too, or its clock and alignment figures suffer beside a world test.
yawscan_test(robot_hil_tests
  SOURCES robot_hil_test.cpp
  LIBS yawscan_hil_process yawscan_sim nlohmann_json::nlohmann_json LABEL hil LOCK simulated_world)
add_dependencies(robot_hil_tests yawscand)
yawscan_test_tools(robot_hil_tests yawscanctl)

yawscan_test(sim_world_hil_tests
  SOURCES sim_world_test.cpp
  LIBS yawscan_hil_process yawscan_drivers nlohmann_json::nlohmann_json LABEL hil LOCK simulated_world)
add_dependencies(sim_world_hil_tests yawscand)
yawscan_test_tools(sim_world_hil_tests yawscanctl yawscan-sim)

yawscan_test(clouds_hil_tests
  SOURCES clouds_hil_test.cpp
  LIBS yawscan_hil_process yawscan_drivers nlohmann_json::nlohmann_json LABEL hil LOCK simulated_world)
add_dependencies(clouds_hil_tests yawscand)
yawscan_test_tools(clouds_hil_tests yawscanctl yawscan-sim)

# The control commands (scan, save, config, counters) on a daemon fed by yawscan-sim.
yawscan_test(control_hil_tests
  SOURCES control_commands_test.cpp
  LIBS yawscan_hil_process yawscan_drivers nlohmann_json::nlohmann_json LABEL hil LOCK simulated_world)
add_dependencies(control_hil_tests yawscand)
yawscan_test_tools(control_hil_tests yawscanctl yawscan-sim)

# The live point stream: record clients, a comparing client and a stalled one on a daemon fed by
# yawscan-sim.
yawscan_test(stream_hil_tests
  SOURCES stream_hil_test.cpp
  LIBS yawscan_hil_process yawscan_drivers nlohmann_json::nlohmann_json LABEL hil LOCK simulated_world)
add_dependencies(stream_hil_tests yawscand)
yawscan_test_tools(stream_hil_tests yawscanctl yawscan-sim)

# 2D mapping while driving: the daemon's mapper on yawscan-sim's box world, scored by `eval
# map2d`, and the same map from the session replayed by `yawscanctl map2d --session`.
yawscan_test(map2d_hil_tests
  SOURCES map2d_hil_test.cpp
  LIBS yawscan_hil_process yawscan_drivers nlohmann_json::nlohmann_json LABEL hil LOCK simulated_world)
add_dependencies(map2d_hil_tests yawscand)
yawscan_test_tools(map2d_hil_tests yawscanctl yawscan-sim)
