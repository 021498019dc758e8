# The goal lies inside a box: unreachable, the robot stops at the closest reachable point.
name: goal_in_obstacle
description: the goal is inside an obstacle; stop at the closest reachable point
time_limit_s: 80
world:
  ceiling_z_m: 2.6
  room: [0, -2.5, 8, 2.5]
  boxes:
    - [5.7, -0.3, 6.3, 0.3, 0.8]
robot:
  start: [1.0, 0.0, 0]
  goal: [6.0, 0.0]
