# Controller heartbeat loss: the simulated ODrive is killed (SIGKILL) 1.5 s after the drive is
# ready. The drive
# must go kLost and, in the log, no non-zero setpoint may follow the last heartbeat by more than
# the heartbeat timeout plus one control period, and by then a zero Set_Input_Vel or an IDLE request
# must have gone to each axis (silence is not a stop: the controller would keep its last velocity).
HIL_PROGRAMS="stereonav-sim-odrive hil-odrive-drive"

hil_inside() {
  hil_candump vcan0
  stereonav-sim-odrive --can vcan0 --nodes 0,1 >sim.log 2>&1 &
  sim=$!
  sleep 0.3
  hil-odrive-drive --can vcan0 --nodes 0,1 --rate-hz 50 --duration-s 5 --expect-loss >drive.log 2>&1 &
  drv=$!
  # Kill it 1.5 s after the drive is ready (program start-up time varies: sanitizers, TCG).
  n=0
  until grep -q -e '-> ready' drive.log || [ $n -ge 50 ]; do sleep 0.1; n=$((n + 1)); done
  sleep 1.5
  kill -9 "$sim"
  echo "killed the simulated ODrive"
  wait "$drv"
  rc=$?
  hil_stop
  cat drive.log
  return $rc
}

hil_check() {
  set -- $(sed -n 's/^limits: axis_vmax=\([^ ]*\) axis_accel=\([^ ]*\).*heartbeat_timeout_ms=\([0-9]*\) max_dt_ms=\([0-9]*\).*/\1 \2 \3 \4/p' inside.log)
  hil-check-candump odrive_heartbeat_loss.candump --nodes 0,1 --rate-hz 50 --vmax "$1" --accel "$2" \
    --silence-ms "$3" --max-step-ms "$4" --min-setpoints 30 --ends-stopped
}
