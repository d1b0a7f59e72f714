# yawscan_sim: simulated devices and their scenes (yawscan-sim). Device behaviour is pure and
# transport-free; the pty runners put it on the wire at the real byte timing.
yawscan_library(yawscan_sim
  SOURCES src/lms_scene.cpp src/lms_device.cpp src/lms_pty.cpp
  PUBLIC_DEPS yawscan_drivers)
