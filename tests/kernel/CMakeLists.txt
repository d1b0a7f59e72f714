# Kernel HIL: the SocketCAN and libgpiod backends against vcan0 and a gpio-sim chip. Not a ctest
# test: tests/kernel/run.sh runs this binary inside a qemu VM on Debian's kernel (the build
# machines have neither CAN nor GPIO); outside the VM every test skips.
add_executable(kernel_hil_tests socketcan_test.cpp gpiod_test.cpp)
target_link_libraries(kernel_hil_tests PRIVATE yawscan_drivers GTest::gtest_main GTest::gmock)
yawscan_target_options(kernel_hil_tests)
