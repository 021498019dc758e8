# A burst of random frames (standard, extended, RTR; random ids, lengths and payloads, so also
# ODrive ids with nonsense) on the bus while the drive runs. Nothing may crash: after the burst
# both simulated axes still send heartbeats and the driver still sends setpoints, and outside the
# burst (between the 7FF "HILGBEG1" and "HILGEND1" marker frames; random frames may use 7FF too)
# every setpoint is finite and within limits; the last Set_Input_Vel of each axis, after the
# burst, is a zero.
HIL_PROGRAMS="stereonav-sim-odrive hil-odrive-drive"

hil_inside() {
  hil_candump vcan0
  stereonav-sim-odrive --can vcan0 --nodes 0,1 >sim.log 2>&1 &
  HIL_PIDS="$HIL_PIDS $!"
  sleep 0.3
  hil-odrive-drive --can vcan0 --nodes 0,1 --rate-hz 50 --duration-s 6 &
  drv=$!
  sleep 1.5
  hil_garbage_burst vcan0
  wait "$drv"
  rc=$?
  hil_stop
  cat sim.log
  return $rc
}

hil_check() {
  set -- $(sed -n 's/^limits: axis_vmax=\([^ ]*\) axis_accel=\([^ ]*\).*max_dt_ms=\([0-9]*\).*/\1 \2 \3/p' inside.log)
  hil-check-candump odrive_garbage.candump --nodes 0,1 --vmax "$1" --accel "$2" --max-step-ms "$3" --window-id 7FF --min-setpoints 50 \
    --ends-stopped
}
