# Tests: unit (per module), hil (real processes and sockets), fuzz (libFuzzer), bench.
function(yawscan_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    YAWSCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" YAWSCAN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  yawscan_target_options(${name})
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${ARG_LABEL})
endfunction()

add_subdirectory(unit)
if(NOT YAWSCAN_CORE_ONLY)
  add_subdirectory(hil)
  if(YAWSCAN_BUILD_BENCHMARKS)
    add_subdirectory(bench)
  endif()
endif()
