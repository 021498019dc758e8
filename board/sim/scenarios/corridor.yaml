# A 12 m corridor, 1.6 m wide, narrowed to 1.1 m by a cabinet half way.
name: corridor
description: drive the length of a corridor past a cabinet that narrows it
time_limit_s: 80
world:
  ceiling_z_m: 2.5
  wall_height_m: 2.0
  room: [0, -0.8, 12, 0.8]
  wall_texture: 0.05                  # painted corridor walls (the pair camera; docs/simulator.md)
  boxes:
    - [5.0, 0.3, 5.6, 0.8, 1.2]
robot:
  start: [0.6, 0.0, 0]
  goal: [11.4, 0.0]
