# yawscan_sim: simulated devices and their scenes (yawscan-sim). Device behaviour is pure and
# transport-free; the pty runners put it on the wire at the real byte timing.
yawscan_library(yawscan_sim
  SOURCES src/lms_scene.cpp src/lms_device.cpp src/lms_pty.cpp
    src/can_hub.cpp src/scan_drive_sim.cpp src/base_sim.cpp src/base_model.cpp
    src/route_follower.cpp src/sim_robot.cpp
    src/servo_amplifier.cpp src/modbus_servo_server.cpp
    src/sim_gpio_chip.cpp
    src/world/world.cpp src/world/world_loader.cpp src/world/ground_truth_files.cpp
    src/world/mesh.cpp src/world/ray_caster.cpp src/world/beam_model.cpp
    src/world_scene.cpp src/simulation.cpp src/static_scan.cpp src/reconstruct_run.cpp src/reconstruct_files.cpp
  PUBLIC_DEPS yawscan_drivers nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::MODBUS yaml-cpp)
# find_world() looks in $YAWSCAN_WORLDS, the source tree's config/worlds, then where they install.
set(YAWSCAN_WORLDS_INSTALL_DIR share/yawscan/worlds)
set_source_files_properties(src/world/world_loader.cpp PROPERTIES
  COMPILE_DEFINITIONS "YAWSCAN_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";YAWSCAN_WORLDS_INSTALLED=\"${CMAKE_INSTALL_PREFIX}/${YAWSCAN_WORLDS_INSTALL_DIR}\"")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/worlds/ DESTINATION ${YAWSCAN_WORLDS_INSTALL_DIR}
  FILES_MATCHING PATTERN "*.yaml")

add_executable(yawscan-sim-lms src/sim_lms_main.cpp)
target_link_libraries(yawscan-sim-lms PRIVATE yawscan_sim CLI11::CLI11 nlohmann_json::nlohmann_json)
yawscan_target_options(yawscan-sim-lms)

add_executable(yawscan-sim-robot src/sim_robot_main.cpp)
target_link_libraries(yawscan-sim-robot PRIVATE yawscan_sim CLI11::CLI11 nlohmann_json::nlohmann_json)
yawscan_target_options(yawscan-sim-robot)

add_executable(yawscan-sim src/sim_main.cpp)
target_link_libraries(yawscan-sim PRIVATE yawscan_sim CLI11::CLI11)
yawscan_target_options(yawscan-sim)
install(TARGETS yawscan-sim RUNTIME DESTINATION bin)

# The reconstruction's live stream: the daemon's stream server fed by the simulated run.
yawscan_library(yawscan_sim_stream
  SOURCES src/reconstruct_stream.cpp
  PUBLIC_DEPS yawscan_sim yawscan_daemon)

add_executable(yawscan-sim-reconstruct src/sim_reconstruct_main.cpp)
target_link_libraries(yawscan-sim-reconstruct PRIVATE yawscan_sim_stream CLI11::CLI11 nlohmann_json::nlohmann_json)
yawscan_target_options(yawscan-sim-reconstruct)
install(TARGETS yawscan-sim-reconstruct RUNTIME DESTINATION bin)
