# A real board with CANopen drives, the e-stop and LED lines, and every optional key.
name: canopen-rig
description: CANopen drives on can0
camera:
  uri: "gige:rig-cam"
  calibration: stereo.yaml
  height_m: 0.6
  pitch_deg: 10
  roll_deg: 0
  yaw_deg: 0
  x_m: 0.05
  y_m: 0
can:
  interface: can0
  protocol: canopen
  node_ids: [2, 3]
  watchdog: off
  watchdog_timeout_ms: 250
  canopen_abort_connection_option: 2
gpio:
  estop_chip: gpiochip0
  estop_line: 17
  estop_active_low: true
  led_chip: gpiochip0
  led_line: 18
  led_active_low: false
robot:
  radius_m: 0.3
  height_m: 0.7
  track_m: 0.45
  wheel_radius_m: 0.1
  gear_ratio: 20
  wheel_direction: [1, -1]
limits:
  v_max_mps: 0.8
  omega_max_radps: 1.2
  acc_lin_mps2: 0.6
  acc_ang_radps2: 2.0
