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
    period_us: 1000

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
