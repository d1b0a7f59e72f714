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
