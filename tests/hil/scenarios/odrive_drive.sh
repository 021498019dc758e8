# Normal driving: the simulated two-axis ODrive and the drive program (OdriveDrive behind the
# SetpointGate) on vcan0 for 5 s. The log must show both axes brought to closed-loop velocity
# control before any motion, Set_Input_Vel at the 50 Hz control rate, every setpoint finite and
# within the wheel limits the gate implies, and the last Set_Input_Vel of each axis a zero.
HIL_PROGRAMS="stereonav-sim-odrive hil-odrive-drive"

hil_inside() {
  hil_candump vcan0
  stereonav-sim-odrive --can vcan0 --nodes 0,1 >sim.log 2>&1 &
  HIL_PIDS="$HIL_PIDS $!"
  sleep 0.3
  hil-odrive-drive --can vcan0 --nodes 0,1 --rate-hz 50 --duration-s 5
  rc=$?
  hil_stop
  cat sim.log
  return $rc
}

hil_check() {
  set -- $(sed -n 's/^limits: axis_vmax=\([^ ]*\) axis_accel=\([^ ]*\).*max_dt_ms=\([0-9]*\).*/\1 \2 \3/p' inside.log)
  hil-check-candump odrive_drive.candump --nodes 0,1 --rate-hz 50 --vmax "$1" --accel "$2" --max-step-ms "$3" --min-setpoints 150 \
    --ends-stopped
}
