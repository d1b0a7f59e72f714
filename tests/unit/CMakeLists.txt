yawscan_test(core_unit_tests
  SOURCES core/latency_histogram_test.cpp core/time_test.cpp
  LIBS yawscan_core LABELS unit)
if(NOT YAWSCAN_CORE_ONLY)
  yawscan_test(drivers_unit_tests
    SOURCES drivers/file_io_test.cpp
    LIBS yawscan_drivers LABELS unit)
  yawscan_test(config_unit_tests
    SOURCES config/loader_test.cpp config/apply_assignments_test.cpp config/shipped_config_test.cpp
    LIBS yawscan_config yawscan_drivers yaml-cpp LABELS unit)
endif()
