# The unmodified `stereonav run --board <sim board on vcan0>` driving on a real SocketCAN bus
# against stereonav-sim-odrive (the app's sim board with can.interface vcan0: no controllers in
# the process, the wheels turn as the encoder estimates on the bus say, simulated time paced to
# real time). 6 s at 10 Hz (the default control rate); 4.5 s after t=0 a burst of random frames (standard, extended, RTR)
# between two 7FF marker frames. The log must show both axes brought to closed-loop velocity
# control before any motion, Set_Input_Vel at 10 Hz, every setpoint outside the burst finite and
# within the board's wheel limits; the app must not crash (it may go FAULT on a random frame that
# reads as a controller error, or that put the simulated ODrive in error: that is a stop, and then no
# setpoint may follow the burst but a zero) and both axes must still be heard after the burst; the
# last Set_Input_Vel of each axis comes after the burst and is a zero.
HIL_PROGRAMS="stereonav-sim-odrive stereonav"
# The app brings OpenCV and its codecs (≈ 190 MB of shared libraries): the initramfs needs the room.
HIL_MEM_MB=1024
# Two vCPUs: the app on one, the simulated ODrive and candump on the other (TCG: the app's cycle
# costs tens of ms of emulated float math).
HIL_SMP=2

# The board, config and scenario files and hil_run_app: shared with the other run_* scenario.
HIL_INCLUDE="lib/run_app.sh"

hil_inside() {
  hil_run_files 6 ""
  hil_candump vcan0
  stereonav-sim-odrive --can vcan0 --nodes 0,1 --step-ms 5 --watchdog-ms 500 >sim.log 2>&1 &
  HIL_PIDS="$HIL_PIDS $!"
  sleep 0.3
  hil_run_app
  sleep 4.5
  hil_garbage_burst vcan0
  wait "$app"
  rc=$?
  sleep 0.3
  hil_stop
  cat run.log
  cat sim.log
  echo "stereonav run exit status $rc"
  # 3: the time limit (or a FAULT on a random frame that read as a controller error); >= 128: crash.
  [ "$rc" -eq 3 ] || echo "FAIL stereonav run exited $rc"
  grep -q '^stereonav run: goal not reached' run.log || echo "FAIL the run did not end through its own exit path"
  return 0
}

hil_check() {
  # Wheel limits (turns/s, turns/s^2) from the board: (v + omega * track / 2) / (2 pi r).
  hil-check-candump run_drive.candump --nodes 0,1 --rate-hz 10 --vmax 1.3927 --accel 1.5916 --max-step-ms 200 \
    --min-setpoints 40 --window-id 7FF --garbage-may-fault --ends-stopped
}
