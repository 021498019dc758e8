# /etc/stereonav/stereonav.yaml: the run config the service starts with (schema: docs/config.md).
# A placeholder from flash/stereonav.yaml: every key left out keeps its default (the board's limits,
# the default map and planner settings). Edit on the robot; the package keeps your changes on upgrade.
# The wiring (camera URI, CAN interface, e-stop and LED lines) is in /etc/stereonav/board.yaml.
control:
  rate_hz: 10
  # At boot the camera may still be enumerating and the controllers powering up: wait for them
  # (retried every second, logged) before giving up with exit 69, which systemd restarts.
  wait_camera_s: 60
  wait_controllers_s: 60
run:
  progress: false
# Goals and `rearm` (after an e-stop, or a start latched by an unclean exit) arrive here: without a
# goal input a latched robot could not be re-armed. /run/stereonav is the unit's RuntimeDirectory.
#   echo rearm | socat - UNIX-SENDTO:/run/stereonav/goal.sock
goal:
  socket: /run/stereonav/goal.sock
