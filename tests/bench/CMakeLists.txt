# Google Benchmark drivers. Not tests: run by hand, results in BENCHMARKS.md.
add_executable(rt_bench rt_bench.cpp)
target_link_libraries(rt_bench PRIVATE yawscan_daemon benchmark::benchmark)
yawscan_target_options(rt_bench)

add_executable(lms_bench lms_bench.cpp)
target_link_libraries(lms_bench PRIVATE yawscan_daemon yawscan_drivers benchmark::benchmark)
yawscan_target_options(lms_bench)

add_executable(clock_bench clock_bench.cpp)
target_link_libraries(clock_bench PRIVATE yawscan_core benchmark::benchmark)
yawscan_target_options(clock_bench)

add_executable(can_bench can_bench.cpp)
target_link_libraries(can_bench PRIVATE yawscan_daemon yawscan_drivers benchmark::benchmark)
yawscan_target_options(can_bench)

add_executable(raycast_bench raycast_bench.cpp)
target_link_libraries(raycast_bench PRIVATE yawscan_sim benchmark::benchmark)
yawscan_target_options(raycast_bench)

add_executable(assembly_bench assembly_bench.cpp)
target_link_libraries(assembly_bench PRIVATE yawscan_core benchmark::benchmark)
yawscan_target_options(assembly_bench)

add_executable(eval_bench eval_bench.cpp)
target_link_libraries(eval_bench PRIVATE yawscan_eval yawscan_sim benchmark::benchmark)
yawscan_target_options(eval_bench)

add_executable(stream_bench stream_bench.cpp)
target_link_libraries(stream_bench PRIVATE yawscan_drivers benchmark::benchmark)
yawscan_target_options(stream_bench)

add_executable(line_extraction_bench line_extraction_bench.cpp)
target_link_libraries(line_extraction_bench PRIVATE yawscan_core benchmark::benchmark)
yawscan_target_options(line_extraction_bench)

add_executable(line_slam_bench line_slam_bench.cpp)
target_link_libraries(line_slam_bench PRIVATE yawscan_core benchmark::benchmark)
yawscan_target_options(line_slam_bench)

add_executable(registration_bench registration_bench.cpp)
target_link_libraries(registration_bench PRIVATE yawscan_sim benchmark::benchmark)
yawscan_target_options(registration_bench)
