# yawscan_core: pure algorithms and types. Header-only Eigen, tl::expected and nanoflann only.
yawscan_library(yawscan_core
  SOURCES src/error.cpp src/latency_histogram.cpp src/scan_clock.cpp
          src/device_clock.cpp src/dead_reckoning.cpp src/scanner_geometry.cpp src/near_miss.cpp
          src/cloud.cpp src/pose_buffer.cpp src/angle_history.cpp
          src/move_compensation.cpp src/scan_builder.cpp src/shadow_filter.cpp src/dynamic_mask.cpp
          src/formats/codec_util.cpp src/formats/cloud_format.cpp src/formats/ply.cpp
          src/formats/pcd.cpp src/formats/three_dtk.cpp src/formats/csv.cpp
          src/formats/pose_text.cpp
          src/map2d/virtual_scan.cpp src/map2d/line_extraction.cpp src/map2d/odometry_model.cpp
          src/map2d/line_slam.cpp
          src/registration/point_selection.cpp src/registration/icp.cpp
          src/registration/scan_pair.cpp src/reconstruct/hex_map.cpp
          src/reconstruct/next_position.cpp src/reconstruct/motion_grid.cpp
          src/reconstruct/reconstruction.cpp
          src/reconstruct/path_follower.cpp
  PUBLIC_DEPS Eigen3::Eigen tl::expected
  PRIVATE_DEPS nanoflann::nanoflann)
