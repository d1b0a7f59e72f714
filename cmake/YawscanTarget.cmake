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

# A static library of one layer: sources, public include dir <dir>/include, warnings.
function(yawscan_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  yawscan_target_options(${name})
endfunction()
