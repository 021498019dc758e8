# The e-stop is pressed for 2 s mid-run: zero at once, latched after the release until the
# (scripted) operator re-arms 0.5 s later, then the robot drives on.
name: estop
description: e-stop pressed and released mid-run; latched until re-armed
time_limit_s: 80
world:
  ceiling_z_m: 2.6
  room: [0, -2, 10, 2]
robot:
  start: [1.0, 0.0, 0]
  goal: [9.0, 0.0]
events:
  - at_s: 5
    estop_s: 2
