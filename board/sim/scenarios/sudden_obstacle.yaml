# Reaction time (summary.json `reaction`): a box appears across the whole corridor 1.2 m ahead of
# the robot's centre while it drives at full speed; the goal beyond becomes unreachable and the
# robot must stop short of the box, without touching it.
name: sudden_obstacle
description: a box appears 1.2 m ahead at full speed and blocks the corridor
time_limit_s: 40
world:
  ceiling_z_m: 2.6
  wall_height_m: 1.5
  room: [0, -0.8, 12, 0.8]
robot:
  start: [1.0, 0.0, 0]
  goal: [11.0, 0.0]
events:
  - at_s: 6
    add_box_ahead: [1.2, 2.0, 0.4, 0.8]   # ahead_m, width_m, depth_m, height_m
