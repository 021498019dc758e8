# The unmodified `stereonav run --board <sim board on vcan0>` against stereonav-sim-odrive, 10 Hz
# (the default control rate), one boot for three safety events (scenario events, times from t=0
# of the loop): the camera drops out at 1.5 s for 0.7 s, the e-stop is pressed at 3.3 s for 0.4 s
# (re-armed 0.5 s after release), and 5 s after t=0 the simulated ODrive is killed (SIGKILL).
# The sim board logs its t=0, the camera's last frame before the dropout and the e-stop with
# CLOCK_REALTIME, the clock of candump's stamps; hil_check judges the candump log against them:
#   camera: last non-zero setpoint <= last frame + max_frame_age (200 ms) + one period + 10 ms
#   e-stop: the first setpoint after it is zero (same cycle) and nothing moves until the release
#   heartbeat loss: no motion later than last heartbeat + 300 ms + one period + 25 ms; HOLD
# and, all run long, closed loop before motion, setpoints at 10 Hz, finite and within limits.
HIL_PROGRAMS="stereonav-sim-odrive stereonav"
# The app brings OpenCV and its codecs (≈ 190 MB of shared libraries): the initramfs needs the room.
HIL_MEM_MB=1024
# Two vCPUs: the app on one, the simulated ODrive and candump on the other (TCG: the app's cycle
# costs tens of ms of emulated float math).
HIL_SMP=2

hil_run_files() {  # $1: time limit (s); $2: the scenario's `events:` (YAML) or nothing
  mkdir -p /tmp/hil
  cat >/tmp/hil/board.yaml <<'YAML'
name: sim-vcan0
description: the simulator board with its controllers on a real SocketCAN bus (HIL)
camera:
  uri: "sim:"
  height_m: 0.5
  pitch_deg: 15
  x_m: 0.1
can:
  interface: vcan0
  protocol: odrive
  node_ids: [0, 1]
robot:
  radius_m: 0.25
  height_m: 0.6
  track_m: 0.40
  wheel_radius_m: 0.08
limits:
  v_max_mps: 0.5
  omega_max_radps: 1.0
  acc_lin_mps2: 0.5
  acc_ang_radps2: 1.5
YAML
  cat >/tmp/hil/config.yaml <<'YAML'
camera:
  width: 64
  height: 48
  fps: 10
control:
  rate_hz: 10
map:
  save: false
YAML
  cat >/tmp/hil/scenario.yaml <<YAML
name: hil
description: straight ahead in an empty room
time_limit_s: $1
world:
  ceiling_z_m: 2.6
  room: [0, -2, 12, 2]
robot:
  start: [1.0, 0.0, 0]
  goal: [11.0, 0.0]
$2
YAML
}
# Starts the app; waits until its loop runs (its t=0 line).
hil_run_app() {
  stereonav run --board /tmp/hil/board.yaml --config /tmp/hil/config.yaml --scenario /tmp/hil/scenario.yaml \
    >run.log 2>&1 &
  app=$!
  n=0
  until grep -q 't=0 at realtime' run.log || [ $n -ge 300 ]; do sleep 0.1; n=$((n + 1)); done
}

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
  local t0 cam a r
  t0="$(sed -n 's/.*t=0 at realtime=\([0-9.]*\).*/\1/p' run.log)"
  cam="$(sed -n 's/^sim camera: dropout .*realtime=\([0-9.]*\).*/\1/p' run.log | head -1)"
  a="$(sed -n 's/^sim event: e-stop asserted .*realtime=\([0-9.]*\).*/\1/p' run.log | head -1)"
  r="$(sed -n 's/^sim event: e-stop released .*realtime=\([0-9.]*\).*/\1/p' run.log | head -1)"
  [[ -n "$t0" && -n "$cam" && -n "$a" && -n "$r" ]] || { echo "FAIL the run log lacks the realtime lines"; return 1; }
  # Wheel limits (turns/s, turns/s^2) from the board: (v + omega * track / 2) / (2 pi r).
  hil-check-candump run_safety.candump --nodes 0,1 --rate-hz 10 --vmax 1.3927 --accel 1.5916 --max-step-ms 200 \
    --min-setpoints 40 --silence-ms 300 --camera-stop "$cam,$(awk "BEGIN{printf \"%.6f\", $t0 + 2.2}")" --stale-ms 200 \
    --estop "$a,$r"
}
