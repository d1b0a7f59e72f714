threads:
  lms_rx:
    priorty: 3
    cpus: [0, x]
log: {level: loud}
