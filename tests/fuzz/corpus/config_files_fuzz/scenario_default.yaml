# The demo: across a 10 m x 6 m room around boxes; at 9 s a box appears on the path ahead
# (environment update); at 5 s the robot is shoved sideways and turned (platform disturbance).
name: default
description: start to goal around obstacles; an obstacle appears on the path mid-run; one push
time_limit_s: 90
world:
  ceiling_z_m: 2.6
  wall_height_m: 1.5
  room: [0, -3, 10, 3]
  # What the pair camera sees (camera.mode pair; docs/simulator.md): painted walls, textured
  # boxes and floor, and a polished floor patch on the way.
  wall_texture: 0.05
  floor_patches:
    - [3.4, -1.5, 4.6, 1.0, 0.03]     # x_min, y_min, x_max, y_max, texture strength
  boxes:
    - [2.6, -1.2, 3.2, 0.6, 0.8]      # x_min, y_min, x_max, y_max, height_m
    - [4.6, 0.9, 5.2, 3.0, 1.0]
    - [7.0, -3.0, 7.6, -1.3, 1.0]
    - [8.2, 1.0, 8.8, 1.6, 0.5]
robot:
  start: [1.0, 0.0, 0]                # x_m, y_m, yaw_deg
  goal: [9.0, 0.0]
events:
  - at_s: 9
    add_box: [5.8, -0.6, 6.3, 0.6, 0.8]
  - at_s: 5
    push: [-0.1, 0.4, 30]             # dx_m, dy_m, dyaw_deg
