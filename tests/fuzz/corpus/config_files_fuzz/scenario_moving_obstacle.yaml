# A box crosses the room ahead of the robot, across its path, once.
name: moving_obstacle
description: a moving obstacle crosses the path ahead
time_limit_s: 80
world:
  ceiling_z_m: 2.6
  room: [0, -3, 10, 3]
  moving:
    - size_m: [0.5, 0.5, 1.0]         # x, y, height
      path_m:
        - [6.0, -2.6]
        - [6.0, 2.6]
      speed_mps: 0.6
      start_s: 3
      bounce: false
robot:
  start: [1.0, 0.0, 0]
  goal: [9.0, 0.0]
