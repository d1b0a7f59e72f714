# yawscan_core: pure algorithms and types. Eigen (and header-only tl::expected) only.
yawscan_library(yawscan_core
  SOURCES src/error.cpp src/latency_histogram.cpp src/scan_clock.cpp
          src/device_clock.cpp src/dead_reckoning.cpp src/scanner_geometry.cpp src/near_miss.cpp
  PUBLIC_DEPS Eigen3::Eigen tl::expected)
