# The unmodified `stereonav run --board <sim board on vcan0>` against stereonav-sim-odrive, 10 Hz
# (the default control rate), one boot for three safety events (scenario events, times from t=0
# of the loop): the camera drops out at 1.5 s for 0.7 s, the e-stop is pressed at 3.3 s for 0.4 s
# (re-armed 0.5 s after release), and 5 s after t=0 the simulated ODrive is killed (SIGKILL).
# The sim board logs its t=0, the camera's last frame before the dropout and the e-stop with
# CLOCK_REALTIME, the clock of candump's stamps; hil_check judges the candump log against them:
#   camera: last non-zero setpoint <= last frame + max_frame_age (200 ms) + one period + 10 ms
#   e-stop: the first setpoint after it is zero (same cycle), nothing moves until the release nor
#           from the release until the scripted re-arm (the latch), and the robot moves after it
#   heartbeat loss: no motion later than last heartbeat + 300 ms + one period + 25 ms, and by
#           then a zero or IDLE request to each axis (silence is not a stop); HOLD
#   the end: the last Set_Input_Vel of each axis is a zero
# and, all run long, closed loop before motion, setpoints at 10 Hz, finite and within limits.
HIL_PROGRAMS="stereonav-sim-odrive stereonav"
# The app brings OpenCV and its codecs (≈ 190 MB of shared libraries): the initramfs needs the room.
HIL_MEM_MB=1024
# Two vCPUs: the app on one, the simulated ODrive and candump on the other (TCG: the app's cycle
# costs tens of ms of emulated float math).
HIL_SMP=2

# The board, config and scenario files and hil_run_app: shared with the other run_* scenario.
HIL_INCLUDE="lib/run_app.sh"

hil_inside() {
  hil_run_files 6 "events:
  - at_s: 1.5
    camera_dropout_s: 0.7
  - at_s: 3.3
    estop_s: 0.4"
  hil_candump vcan0
  stereonav-sim-odrive --can vcan0 --nodes 0,1 --step-ms 5 --watchdog-ms 500 >sim.log 2>&1 &
  sim=$!
  sleep 0.3
  hil_run_app
  sleep 5
  kill -9 "$sim"
  echo "killed the simulated ODrive"
  wait "$app"
  rc=$?
  hil_stop
  cat run.log
  echo "stereonav run exit status $rc"
  # 3: the time limit ended the run (in HOLD: controllers lost); a crash is >= 128.
  [ "$rc" -eq 3 ] || echo "FAIL stereonav run exited $rc"
  grep -q -e '-> HOLD.*controllers lost' run.log || echo "FAIL no HOLD for the lost controllers"
  return 0
}

hil_check() {
  local t0 cam a r m
  t0="$(sed -n 's/.*t=0 at realtime=\([0-9.]*\).*/\1/p' run.log)"
  cam="$(sed -n 's/^sim camera: dropout .*realtime=\([0-9.]*\).*/\1/p' run.log | head -1)"
  a="$(sed -n 's/^sim event: e-stop asserted .*realtime=\([0-9.]*\).*/\1/p' run.log | head -1)"
  r="$(sed -n 's/^sim event: e-stop released .*realtime=\([0-9.]*\).*/\1/p' run.log | head -1)"
  m="$(sed -n 's/^sim event: e-stop re-armed .*realtime=\([0-9.]*\).*/\1/p' run.log | head -1)"
  [[ -n "$t0" && -n "$cam" && -n "$a" && -n "$r" && -n "$m" ]] || { echo "FAIL the run log lacks the realtime lines"; return 1; }
  # Wheel limits (turns/s, turns/s^2) from the board: (v + omega * track / 2) / (2 pi r).
  hil-check-candump run_safety.candump --nodes 0,1 --rate-hz 10 --vmax 1.3927 --accel 1.5916 --max-step-ms 200 \
    --min-setpoints 40 --silence-ms 300 --camera-stop "$cam,$(awk "BEGIN{printf \"%.6f\", $t0 + 2.2}")" --stale-ms 200 \
    --estop "$a,$r,$m" --ends-stopped
}
