threads.lms_rx.priority=90
threads:
  lms_rx: {priority: 80}
