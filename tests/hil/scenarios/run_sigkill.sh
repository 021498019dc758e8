# The app dies while it drives: `stereonav run` (the sim board on vcan0, as run_drive) is killed
# with SIGKILL 4 s after its t=0, while the simulated ODrive goes on. Nothing of the app can send a
# stop then; only the controllers' own watchdog (--watchdog-ms 500, axis.config.watchdog_timeout)
# can. The log must show the app's last Set_Input_Vel moving a wheel, and then, per axis, the
# encoder estimates at velocity 0 within the watchdog time + 100 ms of it (and staying there) and a
# heartbeat in IDLE with the watchdog error within the watchdog time + one heartbeat period
# (100 ms) + 100 ms; before the kill the usual closed loop before motion, 10 Hz, finite, within the
# board's wheel limits. No --ends-stopped here: the last velocity on the bus is the dead app's.
HIL_PROGRAMS="stereonav-sim-odrive stereonav"
# The app brings OpenCV and its codecs (≈ 190 MB of shared libraries): the initramfs needs the room.
HIL_MEM_MB=1024
# Two vCPUs: the app on one, the simulated ODrive and candump on the other.
HIL_SMP=2

# The board, config and scenario files and hil_run_app: shared with the other run_* scenarios.
HIL_INCLUDE="lib/run_app.sh"

hil_inside() {
  hil_run_files 10 ""
  hil_candump vcan0
  stereonav-sim-odrive --can vcan0 --nodes 0,1 --step-ms 5 --watchdog-ms 500 >sim.log 2>&1 &
  HIL_PIDS="$HIL_PIDS $!"
  sleep 0.3
  hil_run_app
  sleep 4
  kill -9 "$app"
  wait "$app"
  rc=$?
  echo "killed stereonav run with SIGKILL: exit status $rc"
  # The controllers alone from here: give their watchdog time to act, and the log time to show it.
  sleep 1.5
  hil_stop
  cat run.log
  cat sim.log
  [ "$rc" -eq 137 ] || echo "FAIL stereonav run was not killed by SIGKILL (status $rc)"
  grep -q -e '-> RUNNING' run.log || echo "FAIL the app never drove before the kill"
  return 0
}

hil_check() {
  # Wheel limits (turns/s, turns/s^2) from the board: (v + omega * track / 2) / (2 pi r).
  hil-check-candump run_sigkill.candump --nodes 0,1 --rate-hz 10 --vmax 1.3927 --accel 1.5916 --max-step-ms 200 \
    --min-setpoints 15 --watchdog-stop 500
}
