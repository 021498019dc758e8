# A dividing wall whose only opening is 0.6 m wide: narrower than the 0.7 m minimum passage, so
# the goal behind it is unreachable and the robot must stop at the closest reachable point (Fig. 5d).
name: narrow_gap
description: the only way to the goal is a 0.6 m gap; stop at the closest reachable point
time_limit_s: 80
world:
  ceiling_z_m: 2.5
  wall_height_m: 1.5
  room: [0, -2.5, 8, 2.5]
  walls:
    - [4.0, -2.5, 4.0, -0.3]          # x0, y0, x1, y1 (axis-aligned)
    - [4.0, 0.3, 4.0, 2.5]
robot:
  start: [1.0, 0.0, 0]
  goal: [7.0, 0.0]
