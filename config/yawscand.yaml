# yawscand configuration. Every key is documented in docs/config.md; absent keys take their
# defaults (`yawscanctl config show FILE` prints the effective configuration).

daemon:
  control_socket: /run/yawscand/control.sock  # Unix socket for yawscanctl
  control_socket_mode: "0660"                 # who may talk to the daemon: owner and group
  control_socket_group: ""                    # group of the socket; "" = the daemon's group
  stop_timeout_ms: 1000                       # SIGTERM to exit, at most

log:
  level: info              # trace, debug, info, warn, error, critical, off
  rt_ring_capacity: 256    # log records buffered per hard-timed thread
  drain_period_ms: 20      # how often the log thread empties those rings

memory:
  lock: true               # mlockall(MCL_CURRENT | MCL_FUTURE); a warning where refused
  prefault_stack_kib: 256  # stack touched on each hard-timed thread before it starts
  prefault_heap_mib: 16    # heap touched once at start and kept by malloc
  thread_stack_kib: 512    # every thread's stack (locked: all resident)

supervisor:
  check_period_ms: 100     # heartbeat comparison period
  stall_timeout_ms: 500    # a hard-timed thread this silent stops the systemd watchdog

# The hard-timed threads (docs/architecture.md). policy: fifo (SCHED_FIFO) or other.
threads:
  lms_rx:
    enabled: true
    policy: fifo
    priority: 80
    cpus: []
    period_us: 1000
  can_rx:
    enabled: true
    policy: fifo
    priority: 80
    cpus: []
    period_us: 1000
  gpio_rx:
    enabled: true
    policy: fifo
    priority: 75
    cpus: []
    period_us: 1000
  assembler:
    enabled: true
    policy: fifo
    priority: 70
    cpus: []
    period_us: 1000         # and woken by every LMS line: its points are out at once

# The SICK LMS 291 (docs/config.md "lms"). A missing device is not an error: the daemon keeps
# trying every reconnect_ms and shows why in `yawscanctl status`.
lms:
  enabled: true
  device: /dev/lms291       # the udev symlink of systemd/99-lms291.rules
  baud: 500000              # streaming baud: 9600, 19200, 38400, 500000 (RS-422 only)
  variant: "180x1"          # 180x1, 180x0.5, 100x1, 100x0.5, 100x0.25
  units: mm                 # mm (8 m in mode 0) or cm (80 m)
  measuring_mode: 0         # value layout: 0 (13 bits + fields + dazzle) ... 6, 15
  internal_delay_us: 6667   # sweep end to first byte (docs/lms-timing.md)
  stall_periods: 3          # no scan for this many scan periods: stalled, restart the stream
  reconnect_ms: 1000        # retry period while the unit is missing
  ring_capacity: 64         # scans buffered for the assembler (drop-newest when full)
  any_status_family: false  # accept status bytes of other LMS families than xx6

# The CAN bus of the scanDrive encoder and the robot base (docs/protocols.md "CAN").
can:
  enabled: true
  backend: socketcan        # socketcan (AF_CAN raw socket) or user (the simulator's bus)
  interface: can0           # the SocketCAN interface, or the user-space bus's name
  reconnect_ms: 500         # retry period while the bus is missing
  silent_ms: 200            # no frame this long: the bus is reported silent
  ring_capacity: 4096       # samples buffered per kind for the assembler

# The scanDrive: encoder frames and the alignment of the drive's microsecond clock.
scan_drive:
  encoder_id: 0x181         # CAN identifier of the encoder frame
  ticks_per_rev: 16384      # encoder counts per revolution
  zero_offset_deg: 0.0      # drive angle at encoder count 0
  rate_hz: 1000             # nominal encoder frame rate
  clock_window: 2000        # encoder frames in the clock fit
  clock_reset_ms: 200       # a drive-time jump beyond this restarts the fit (a drive reboot)
  clock_min_delay_us: 150   # shortest latch-to-reception delay: 8-byte frame at 1 Mbit/s + drive
  index_tolerance_deg: 1.0  # index pulse vs. encoder zero; beyond this it is counted and logged

# The robot base (ATRV-like skid steer) on CAN.
base:
  wheels_id: 0x201          # left/right wheel counts
  gyro_id: 0x202            # fibre-optic gyro yaw rate
  incline_id: 0x203         # inclinometer pitch/roll
  sonar_id: 0x204           # sonar ranges, four per frame
  command_id: 0x101         # velocity command (v, omega) with heartbeat
  estop_id: 0x080           # emergency stop
  wheels_rate_hz: 100       # nominal rates, for the status
  gyro_rate_hz: 200
  ticks_per_metre: 10000.0  # wheel counts per metre of travel
  track_m: 0.6              # effective skid-steer track width
  command_period_ms: 50     # velocity commands (heartbeats) this often
  command_timeout_ms: 250   # the base stops when commands stop this long
  max_speed_m_s: 1.0        # commands are clamped to these
  max_turn_rad_s: 1.5
  initial_x_m: 0.0          # where the base starts in the world frame (dead reckoning)
  initial_y_m: 0.0
  initial_z_m: 0.0
  initial_yaw_deg: 0.0

# The scanDrive's servo amplifier on Modbus (docs/protocols.md "Modbus register map").
servo:
  enabled: true
  transport: rtu            # rtu (RS-485) or tcp
  host: 127.0.0.1           # tcp
  port: 502                 # tcp
  device: /dev/scandrive    # rtu
  baud: 115200              # rtu: 9600, 19200, 38400, 57600, 115200
  parity: even              # rtu: none, even, odd (8 data bits, 1 stop bit)
  slave_id: 1
  poll_ms: 100              # status poll period
  timeout_ms: 100           # per request
  retries: 2                # extra tries before the amplifier counts as lost
  reconnect_ms: 1000        # retry period while lost
  enable_on_start: true     # enable the drive when the daemon starts
  speed_deg_s: 90.0         # set point written at start (unless scanner.match_drive_speed)
  max_speed_deg_s: 360.0    # `yawscanctl drive speed` refuses more

# The scanDrive's GPIO lines (docs/protocols.md "GPIO lines").
gpio:
  enabled: true
  backend: gpiod            # gpiod (libgpiod, /dev/gpiochipN) or user (the simulator's chip)
  chip: gpiochip0           # the chip, or the user-space chip's name
  index_line: SCANDRIVE_INDEX   # line names, as the chip labels them
  index_edge: rising        # rising or falling
  enable_line: SCANDRIVE_ENABLE # output: drive enable ("" = none)
  lamp_line: STATUS_LAMP    # output: status lamp ("" = none)
  reconnect_ms: 1000
  ring_capacity: 256        # index edges buffered for the assembler

# The 3D scanner: pattern, drive speed, and the calibrated mount (docs/config.md "scanner").
scanner:
  pattern: yawing           # yawing (vertical fan, 360 deg per scan) or yawing_top (180 deg)
  drive_step_deg: 1.0       # drive turn per LMS line: 1 deg at 75 Hz = 75 deg/s, 4.8 s a scan
  match_drive_speed: true   # the servo's set point = drive_step_deg x the LMS line rate
  drive_x_m: 0.1            # the drive axis's flange in the base frame
  drive_y_m: 0.0
  drive_z_m: 0.55
  drive_yaw_deg: 0.0        # drive angle 0 against the base's x axis
  axis_roll_deg: 0.0        # tilt of the drive axis (calibrated)
  axis_pitch_deg: 0.0
  lms_x_m: 0.0              # the LMS's optical centre on the drive at angle 0
  lms_y_m: 0.0
  lms_z_m: 0.1
  range_bias_m: 0.0         # measured minus true range (calibrated)
  min_range_m: 0.1          # nearer returns are dropped
  max_range_m: 80.0
  shadow_filter_deg: 10.0   # mixed pixels and grazing returns dropped (0 = off)
  max_extrapolation_ms: 50  # a beam's pose may lie this far past the newest odometry
  line_wait_ms: 40          # a line waits this long for its drive angles and poses

# Finished 3D clouds (docs/config.md "clouds", docs/formats.md).
clouds:
  pool: 3                   # clouds allocated at start
  max_points: 131072        # per cloud (a 0.5 deg yawing scan: 130,320)
  max_lines: 4096           # per cloud
  keep_partial: false       # also hand on the partial scans (start, stop, gaps)
  out_dir: ""               # where scanNNN.* are written; "" = not written
  formats: [ply]            # ply, ply_ascii, pcd, pcd_ascii, 3dtk, 3dtk_reflectance, csv
  keep: 0                   # 0 = keep every scan's files; n = only the newest n

# The session recording for `yawscanctl replay` (docs/config.md "recording").
recording:
  enabled: false
  dir: /var/lib/yawscand/sessions  # one directory per daemon start
  ring_capacity: 16384      # records buffered for the writer

# The live point stream over TCP (docs/config.md "stream", docs/protocols.md "Point stream").
stream:
  enabled: true
  bind: 127.0.0.1           # 0.0.0.0 or :: to serve every interface
  port: 5417                # 0 = any free port (logged as `stream: HOST:PORT`)
  max_clients: 32
  client_queue_blocks: 512  # data messages queued per client; full = its oldest dropped
  subscribe_timeout_ms: 5000
  idle_timeout_s: 30        # a client reading nothing this long while data waits is closed
  status_period_ms: 1000
  send_buffer_kib: 0        # SO_SNDBUF per client; 0 = the kernel's default
  ring_capacity: 65536      # points and markers from the assembler (~4.8 s)
  priority: 20              # the streamer's SCHED_FIFO priority (0 = normal scheduling)

# 2D line mapping while driving (docs/config.md "map2d", docs/map2d.md).
map2d:
  enabled: false
  out_dir: ""               # map.json, map.svg, map.png here; empty = only in `status`
  virtual_scan: farthest    # farthest (paper 001); nearest, slice: the baselines
  min_z_m: 0.3              # height band above the base origin: above steps,
  max_z_m: 2.2              # below ceilings seen through doors
  min_range_m: 0.4
  max_range_m: 25.0
  sigma_range_m: 0.015
  sigma_bearing_deg: 0.25
  sigma_motion_m: 0.01
  farthest_band_sigmas: 3.0 # farthest: mean of the points within 3 sigma_range_m of it; 0 = it alone
  farthest_min_top_m: 2.5   # farthest: a surface ending lower with something seen beyond it is an
                            # object standing free: a landmark, not a wall in the map; 0 = no check
  farthest_drop_overhangs: true  # farthest: no point from a surface over open space (a lintel)
  max_tilt_change_deg: 1.0  # no points from the lines before the base's tilt last moved this far
                            # (a step crossed during the scan bends it); 0 = every line
  segment_heading_sigma_deg: 0.115  # a segment's angle is no better: the scan's heading drift
  faces_have_sides: true    # a feature is one face of a wall: not matched with the robot behind it
  min_observations: 2       # features published (files, eval) once seen this often
  wheelbase_m: 0.0          # 0 = base.track_m
  wheel_noise_m2_per_m: 0.00025
  step_noise_m2_per_rad: 0.03  # and per radian the base's tilt changes: wheels spin on steps
  tilt_deadband_deg: 0.2    # tilt changes within this are the inclinometer's noise
  write_period_s: 10        # 0 = only when the daemon stops
  overlay_scans: true
  queue: 8
