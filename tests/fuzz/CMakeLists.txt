# libFuzzer targets for every parser (clang; `cmake --preset fuzz`). tests/fuzz/run.sh runs
# each for a bounded time from its seed corpus.
function(yawscan_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  yawscan_target_options(${name})
endfunction()

yawscan_fuzzer(config_fuzz config_fuzz.cpp yawscan_config)
yawscan_fuzzer(control_fuzz control_fuzz.cpp yawscan_daemon)
yawscan_fuzzer(lms_fuzz lms_fuzz.cpp yawscan_drivers)
yawscan_fuzzer(gpio_fuzz gpio_fuzz.cpp yawscan_drivers)
yawscan_fuzzer(can_fuzz can_fuzz.cpp yawscan_drivers)
yawscan_fuzzer(stream_fuzz stream_fuzz.cpp yawscan_drivers)
yawscan_fuzzer(world_fuzz world_fuzz.cpp yawscan_sim)
yawscan_fuzzer(cloud_fuzz cloud_fuzz.cpp yawscan_core)
yawscan_fuzzer(truth_fuzz truth_fuzz.cpp yawscan_eval)
yawscan_fuzzer(session_fuzz session_fuzz.cpp yawscan_daemon)
