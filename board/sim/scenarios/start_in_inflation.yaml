# The robot starts 0.3 m from a box: clear of it, but inside the lethal inflation (0.35 m). The
# planner escapes to free space first.
name: start_in_inflation
description: start pose inside the inflation of an obstacle
time_limit_s: 80
world:
  ceiling_z_m: 2.6
  room: [0, -2, 9, 2]
  boxes:
    - [2.0, 0.3, 3.2, 1.0, 1.0]
robot:
  start: [2.2, 0.0, 0]
  goal: [8.0, 0.0]
