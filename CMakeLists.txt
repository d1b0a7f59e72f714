# yawscan: real-time 3D laser scanning daemon. Top-level build: one static library per layer.
cmake_minimum_required(VERSION 3.25)
project(yawscan VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(YAWSCAN_WERROR "Treat warnings as errors (CI)" OFF)
option(YAWSCAN_BUILD_TESTS "Build the tests" ON)
option(YAWSCAN_BUILD_BENCHMARKS "Build the Google Benchmark drivers" ON)
option(YAWSCAN_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(YAWSCAN_CORE_ONLY "Build only yawscan_core and its tests (cross builds)" OFF)

include(YawscanTarget)
include(YawscanDependencies)

add_subdirectory(core)
if(NOT YAWSCAN_CORE_ONLY)
  add_subdirectory(drivers)
  add_subdirectory(config)
  add_subdirectory(daemon)
  add_subdirectory(tools)
endif()

if(YAWSCAN_BUILD_TESTS OR YAWSCAN_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(tests)
endif()
