# Tests: unit (per module), hil (real processes and sockets), fuzz (libFuzzer), bench.
function(yawscan_test name)
  # LOCK: tests sharing it never run at the same time (ctest RESOURCE_LOCK).
  cmake_parse_arguments(ARG "" "LABEL;LOCK" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    YAWSCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" YAWSCAN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  yawscan_target_options(${name})
  # GoogleTest and GoogleMock parsed once per test binary, not once per file.
  target_precompile_headers(${name} PRIVATE <gtest/gtest.h> <gmock/gmock.h>)
  set(lock)
  if(ARG_LOCK)
    set(lock RESOURCE_LOCK ${ARG_LOCK})
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${ARG_LABEL} ${lock})
  # One target per label builds just those tests (the TSan stage builds pipeline and hil only).
  if(NOT TARGET yawscan_tests_${ARG_LABEL})
    add_custom_target(yawscan_tests_${ARG_LABEL})
  endif()
  add_dependencies(yawscan_tests_${ARG_LABEL} ${name})
endfunction()

if(YAWSCAN_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(NOT YAWSCAN_BUILD_TESTS)
  return()
endif()
add_subdirectory(unit)
if(NOT YAWSCAN_CORE_ONLY)
  add_subdirectory(hil)
  add_subdirectory(kernel)
  if(YAWSCAN_BUILD_BENCHMARKS)
    add_subdirectory(bench)
  endif()
endif()

if(NOT YAWSCAN_CORE_ONLY)
  add_test(NAME service.unit_file_checks
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/service/check_unit.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:yawscand>)
  set_tests_properties(service.unit_file_checks PROPERTIES LABELS service)
endif()
