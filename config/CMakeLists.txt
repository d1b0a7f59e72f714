# yawscan_config: the configuration schema (typed sections) and its YAML binding.
# config/yawscand.yaml beside this file is the shipped default; docs/config.md documents it.
yawscan_library(yawscan_config
  SOURCES src/loader.cpp src/yaml_binders.cpp
  PUBLIC_DEPS yawscan_core tl::expected
  PRIVATE_DEPS yawscan_drivers yaml-cpp)
