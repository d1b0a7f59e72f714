# The one place that sets the language standard and warnings for every yawscan target.
#
# Warning set: -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow
# -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual -Wdouble-promotion -Wformat=2
# -Wimplicit-fallthrough; -Werror when YAWSCAN_WERROR is ON. -Wnull-dereference is left out:
# g++ 12 reports false positives inside libstdc++'s std::string at -O2 (through CLI11).
function(yawscan_target_options target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow
    -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual
    -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
  if(YAWSCAN_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# The headers nearly every translation unit includes, parsed once per target instead of once per
# file (a precompiled header; Eigen alone is ~1.4 s of each file's compile). Every library and test
# target links yawscan_core, which brings Eigen and tl::expected. Sources still include what they
# use: the precompiled header only saves the parse.
set(YAWSCAN_PCH_HEADERS
  <algorithm> <array> <chrono> <cmath> <cstddef> <cstdint> <functional> <memory> <optional>
  <span> <string> <string_view> <utility> <vector> <Eigen/Core> <Eigen/Geometry>
  <tl/expected.hpp>)

# A static library of one layer: sources, public include dir <dir>/include, warnings, the common
# precompiled header (its own: the layers' compile definitions differ).
function(yawscan_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  yawscan_target_options(${name})
  target_precompile_headers(${name} PRIVATE ${YAWSCAN_PCH_HEADERS})
endfunction()
