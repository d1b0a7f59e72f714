# Hardware-in-the-loop tests: the real binaries as processes, over real sockets and signals.
yawscan_test(daemon_hil_tests
  SOURCES process.cpp daemon_process_test.cpp
  LIBS nlohmann_json::nlohmann_json LABEL hil)
add_dependencies(daemon_hil_tests yawscand yawscanctl)
