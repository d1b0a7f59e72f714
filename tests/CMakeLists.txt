# Tests: unit (per module), hil (real processes and sockets), fuzz (libFuzzer), bench.

# Where the HIL tests find the programs they drive but do not test: yawscanctl and the simulators
# (<dir>/tools/...). Empty: this build tree. The sanitizer presets point it at the release tree, so
# that they build only the daemon and what runs in the test processes, and the simulators run at
# full speed beside a sanitized daemon.
set(YAWSCAN_TOOLS_DIR "" CACHE PATH "Build tree whose tools/ the HIL tests run (empty: this one)")
if(YAWSCAN_TOOLS_DIR)
  set(yawscan_tools_tree "${YAWSCAN_TOOLS_DIR}")
else()
  set(yawscan_tools_tree "${PROJECT_BINARY_DIR}")
endif()

# The compile definitions every test shares (the precompiled header must see the same ones).
function(yawscan_test_definitions target)
  target_compile_definitions(${target} PRIVATE
    YAWSCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" YAWSCAN_BINARY_DIR="${PROJECT_BINARY_DIR}"
    YAWSCAN_TOOLS_DIR="${yawscan_tools_tree}/tools")
endfunction()

# A HIL test's dependency on programs it only drives: built here unless YAWSCAN_TOOLS_DIR names
# another tree (which the caller builds first).
function(yawscan_test_tools target)
  if(NOT YAWSCAN_TOOLS_DIR)
    add_dependencies(${target} ${ARGN})
  endif()
endfunction()

function(yawscan_test name)
  # LOCK: tests sharing it never run at the same time (ctest RESOURCE_LOCK). They are the suite's
  # critical path (one after the other, ~130 s): a high COST starts them first, beside the rest,
  # when ctest has no timings yet (a clean clone).
  cmake_parse_arguments(ARG "" "LABEL;LOCK" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock)
  yawscan_test_definitions(${name})
  yawscan_target_options(${name})
  target_precompile_headers(${name} REUSE_FROM yawscan_test_pch)
  set(lock)
  if(ARG_LOCK)
    set(lock RESOURCE_LOCK ${ARG_LOCK} COST 1000)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${ARG_LABEL} ${lock})
  # One target per label builds just those tests (the sanitizer stages build pipeline and hil only).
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

# GoogleTest, GoogleMock and the common headers (YAWSCAN_PCH_HEADERS) parsed once per build tree,
# not once per test binary: every test reuses this target's precompiled header.
add_library(yawscan_test_pch OBJECT pch_anchor.cpp)
target_link_libraries(yawscan_test_pch PRIVATE GTest::gtest GTest::gmock yawscan_core)
yawscan_test_definitions(yawscan_test_pch)
yawscan_target_options(yawscan_test_pch)
target_precompile_headers(yawscan_test_pch PRIVATE <gtest/gtest.h> <gmock/gmock.h>
  ${YAWSCAN_PCH_HEADERS})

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
