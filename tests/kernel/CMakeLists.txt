# Kernel HIL: the SocketCAN and libgpiod backends against vcan0 and a gpio-sim chip, and the
# daemon on both. Not a ctest test: tests/kernel/run.sh runs this binary inside a qemu VM on
# Debian's kernel (the build machines have neither CAN nor GPIO); outside the VM every test skips.
add_executable(kernel_hil_tests
  socketcan_test.cpp gpiod_test.cpp daemon_kernel_test.cpp)
target_link_libraries(kernel_hil_tests PRIVATE
  yawscan_hil_process yawscan_sim yawscan_drivers nlohmann_json::nlohmann_json GTest::gtest_main GTest::gmock)
yawscan_test_definitions(kernel_hil_tests)
yawscan_target_options(kernel_hil_tests)
add_dependencies(kernel_hil_tests yawscand)
yawscan_test_tools(kernel_hil_tests yawscanctl)
