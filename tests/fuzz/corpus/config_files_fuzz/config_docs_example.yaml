camera:
  max_frame_age_ms: 150
control:
  rate_hz: 20
  v_max_mps: 0.3
goal:
  socket: /run/stereonav/goal.sock
run:
  abort_on_allocation: true
