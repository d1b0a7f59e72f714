# Every external dependency, found from Debian's packages (tools/setup.sh installs them).
# Nothing is fetched or vendored.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tl-expected REQUIRED)
find_package(nanoflann REQUIRED)
find_package(Threads REQUIRED)

if(NOT YAWSCAN_CORE_ONLY)
  find_package(yaml-cpp REQUIRED)
  find_package(spdlog REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(PNG REQUIRED)
  find_package(ZLIB REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
  pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
  pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod<2)  # the v1.6 API

  # libreaderwriterqueue-dev installs headers only, without a CMake config.
  find_path(READERWRITERQUEUE_INCLUDE_DIR readerwriterqueue/readerwriterqueue.h REQUIRED)
  add_library(readerwriterqueue INTERFACE IMPORTED)
  target_include_directories(readerwriterqueue SYSTEM INTERFACE ${READERWRITERQUEUE_INCLUDE_DIR})
endif()

if(YAWSCAN_BUILD_TESTS)
  if(CMAKE_CROSSCOMPILING)
    # The host's libgtest is x86-64: build GoogleTest from Debian's sources for the target.
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  else()
    find_package(GTest REQUIRED)
  endif()
  include(GoogleTest)
endif()
if(YAWSCAN_BUILD_BENCHMARKS AND NOT YAWSCAN_CORE_ONLY)
  find_package(benchmark REQUIRED)
endif()
