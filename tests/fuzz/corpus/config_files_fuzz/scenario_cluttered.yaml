# A 10 m x 8 m room with a dozen boxes of different heights between start and goal.
name: cluttered
description: find a way through a cluttered room
time_limit_s: 100
world:
  ceiling_z_m: 2.6
  room: [0, -4, 10, 4]
  boxes:
    - [2.0, -0.9, 2.5, -0.3, 0.6]
    - [2.2, 0.8, 2.8, 1.5, 1.0]
    - [3.4, -2.5, 4.0, -1.8, 0.8]
    - [3.6, 0.0, 4.1, 0.5, 0.4]
    - [4.6, 1.6, 5.4, 2.2, 1.2]
    - [5.0, -1.2, 5.5, -0.6, 0.7]
    - [5.6, 0.4, 6.1, 1.0, 0.9]
    - [6.6, -2.4, 7.2, -1.6, 1.0]
    - [6.8, -0.5, 7.3, 0.1, 0.5]
    - [7.6, 1.2, 8.1, 1.8, 0.8]
    - [8.2, -1.4, 8.7, -0.9, 0.6]
    - [1.0, 2.5, 1.6, 3.2, 1.0]
robot:
  start: [0.7, 0.0, 0]
  goal: [9.3, 0.5]
