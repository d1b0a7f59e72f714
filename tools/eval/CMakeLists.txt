# yawscan_eval: scoring clouds against the simulator's ground truth (yawscanctl eval): the truth
# files, exact distances to the true surfaces, and per-cloud statistics.
yawscan_library(yawscan_eval
  SOURCES src/truth_files.cpp src/surface_distance.cpp src/cloud_eval.cpp src/map2d_eval.cpp
          src/reconstruct_eval.cpp src/map2d_eval_svg.cpp
  PUBLIC_DEPS yawscan_core
  PRIVATE_DEPS yawscan_drivers)
