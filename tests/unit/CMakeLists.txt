yawscan_test(core_unit_tests
  SOURCES core/latency_histogram_test.cpp core/time_test.cpp core/scan_clock_test.cpp
          core/device_clock_test.cpp core/dead_reckoning_test.cpp
          core/scanner_geometry_test.cpp core/near_miss_test.cpp
          core/pose_buffer_test.cpp core/angle_history_test.cpp
          core/move_compensation_test.cpp core/scan_builder_test.cpp
          core/cloud_formats_test.cpp core/shadow_filter_test.cpp
          core/virtual_scan_test.cpp core/line_extraction_test.cpp core/odometry_model_test.cpp
          core/line_slam_test.cpp core/point_selection_test.cpp core/icp_test.cpp
          core/pose_text_test.cpp core/dynamic_mask_test.cpp core/hex_map_test.cpp
          core/next_position_test.cpp core/motion_grid_test.cpp core/reconstruction_test.cpp
          core/path_follower_test.cpp
  LIBS yawscan_core LABEL unit)
if(NOT YAWSCAN_CORE_ONLY)
  yawscan_test(drivers_unit_tests
    SOURCES drivers/file_io_test.cpp drivers/lms_frame_test.cpp drivers/lms_framer_test.cpp
            drivers/lms_messages_test.cpp drivers/lms_timestamps_test.cpp
            drivers/servo_registers_test.cpp
            drivers/gpio_messages_test.cpp drivers/gpio_chip_test.cpp
            drivers/can_frames_test.cpp drivers/cloud_files_test.cpp
            drivers/stream_messages_test.cpp drivers/stream_client_test.cpp
            drivers/stream_meter_test.cpp drivers/stream_recorder_test.cpp
            drivers/carmen_log_test.cpp drivers/line_map_files_test.cpp
    LIBS yawscan_drivers LABEL unit)
  yawscan_test(config_unit_tests
    SOURCES config/loader_test.cpp config/apply_assignments_test.cpp config/shipped_config_test.cpp
    LIBS yawscan_config yawscan_drivers yaml-cpp LABEL unit)
endif()
if(NOT YAWSCAN_CORE_ONLY)
  yawscan_test(daemon_unit_tests
    SOURCES daemon/spsc_ring_test.cpp daemon/periodic_loop_test.cpp daemon/rt_log_test.cpp
            daemon/thread_setup_test.cpp daemon/heartbeat_monitor_test.cpp
            daemon/control_protocol_test.cpp daemon/control_server_test.cpp
            daemon/session_format_test.cpp daemon/scanner_setup_test.cpp
            daemon/stream_server_test.cpp
            daemon/counters_test.cpp daemon/control_requests_test.cpp daemon/cloud_writer_test.cpp
            daemon/map_builder_test.cpp
    LIBS yawscan_daemon LABEL pipeline)
  # Its own binary: it replaces the global operator new to count allocations.
  yawscan_test(rt_alloc_tests
    SOURCES daemon/rt_alloc_test.cpp
    LIBS yawscan_daemon LABEL pipeline)
endif()
if(NOT YAWSCAN_CORE_ONLY)
  yawscan_test(sim_unit_tests
    SOURCES sim/lms_device_test.cpp sim/servo_amplifier_test.cpp sim/can_hub_test.cpp
            sim/mesh_test.cpp sim/ray_caster_test.cpp sim/beam_model_test.cpp
            sim/route_follower_test.cpp sim/base_model_test.cpp sim/base_sim_test.cpp
            sim/world_test.cpp sim/world_loader_test.cpp sim/ground_truth_files_test.cpp
            sim/shipped_worlds_test.cpp
            sim/world_scene_test.cpp sim/static_scan_test.cpp sim/reconstruct_run_test.cpp
    LIBS yawscan_sim nlohmann_json::nlohmann_json LABEL unit)
  # Its own binary: it replaces the global operator new to count allocations.
  yawscan_test(sim_alloc_tests
    SOURCES sim/ray_caster_alloc_test.cpp
    LIBS yawscan_sim LABEL unit)
endif()
if(NOT YAWSCAN_CORE_ONLY)
  yawscan_test(eval_unit_tests
    SOURCES eval/truth_files_test.cpp eval/surface_distance_test.cpp eval/reconstruct_eval_test.cpp eval/cloud_eval_test.cpp eval/map2d_eval_test.cpp
    LIBS yawscan_eval yawscan_sim yawscan_drivers LABEL unit)
endif()
