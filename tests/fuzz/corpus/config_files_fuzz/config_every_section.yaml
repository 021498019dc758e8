# Every section of the run config (docs/config.md), values inside their ranges.
camera:
  mode: pair
  width: 640
  height: 480
  fps: 10
  hfov_deg: 90
  sensor: module
  seed: 1
  max_frame_age_ms: 200
  resume_frames: 3
stereo:
  matcher: sgm
  threads: 2
  sgm_paths: 5
  sgm_p1: 30
  sgm_p2: 120
perception:
  sigma_d_px: 0.5
  max_sigma_z_m: 0.2
  full_weight_sigma_m: 0.05
  max_jump_px: 1.0
  max_jump_ratio: 0.1
  jump_radius_px: 2
  min_support: 3
control:
  rate_hz: 10
  omega_max_radps: 0.8
  acc_lin_mps2: 0.4
  acc_ang_radps2: 1.2
  wait_camera_s: 5
  wait_controllers_s: 5
map:
  resolution_m: 0.1
  size_m: [20, 12]
  origin_m: [-2, -6]
  hit: 4
  miss: 2
  occupied_above: 5
  free_below: -2
  save: false
planner:
  min_passage_width_m: 0.7
  drift_margin_m: 0.05
  inflation_m: 0.5
  allow_unknown: true
  unknown_shadow_m: 0.3
goal:
  position_m: [8.5, 1.0]
  file: goal.txt
run:
  time_limit_s: 60
  abort_on_allocation: false
  progress: false
  progress_period_s: 1
  counters_period_s: 10
  state_dir: state
realtime:
  lock_memory: false
  priority: 0
  cpu: -1
  optional: true
compute: cpu
