# The camera delivers nothing for 2 s mid-run: the robot must hold (stale input), then resume.
name: camera_dropout
description: camera dropout mid-run; hold, then resume
time_limit_s: 80
world:
  ceiling_z_m: 2.6
  room: [0, -2, 10, 2]
  boxes:
    - [4.0, -0.6, 4.6, 0.4, 0.8]
robot:
  start: [1.0, 0.0, 0]
  goal: [9.0, 0.0]
events:
  - at_s: 6
    camera_dropout_s: 2
