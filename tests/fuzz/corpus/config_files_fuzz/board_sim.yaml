# The simulator as a board: the same schema as a real board (docs/config.md, "Board files").
# The camera renders the simulated world; the motor controllers are simulated ODrives on the
# in-process CAN bus; the e-stop is the scenario's scripted one.
name: sim
description: simulated diff-drive robot with a stereo camera (board/sim)
camera:
  uri: "sim:"
  height_m: 0.5
  pitch_deg: 15
  roll_deg: 0
  yaw_deg: 0
  x_m: 0.1
  y_m: 0
can:
  interface: sim
  protocol: odrive
  node_ids: [0, 1]
gpio:
  estop_chip: sim
  estop_line: 0
  estop_active_low: true
robot:
  radius_m: 0.25
  height_m: 0.6
  track_m: 0.40
  wheel_radius_m: 0.08
  gear_ratio: 1
  wheel_direction: [1, 1]
limits:
  v_max_mps: 0.5
  omega_max_radps: 1.0
  acc_lin_mps2: 0.5
  acc_ang_radps2: 1.5
