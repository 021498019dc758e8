# The hardware composition (app/run/compose_hw.cpp, the code path of the real boards) in HIL: a
# board file that is not the simulator's — a `replay:` camera (hil-replay-floor's recording of an
# empty floor, 64x48 disparity, with its calibration.yaml), SocketCAN on vcan0, protocol odrive,
# no e-stop line (neither the host nor Debian's VM kernel has a GPIO simulator, docs/hil.md) —
# against stereonav-sim-odrive. Real clock, wheel odometry from the encoder estimates on the bus,
# goal 8 m ahead, run.time_limit_s 6. The log must show both axes brought to closed-loop velocity
# control before any motion, Set_Input_Vel at 10 Hz, finite and within the board's wheel limits,
# and the last Set_Input_Vel of each axis a zero; the app must drive (RUNNING) on the replay camera
# and end through its own path at the time limit (status 3). The run is recorded (--record) and
# `stereonav replay` of the recording must reproduce every frame sent and every /cmd_vel.
HIL_PROGRAMS="stereonav-sim-odrive stereonav hil-replay-floor"
# The app brings OpenCV and its codecs (≈ 190 MB of shared libraries): the initramfs needs the room.
HIL_MEM_MB=1024
# Two vCPUs: the app on one, the simulated ODrive and candump on the other.
HIL_SMP=2

hil_inside() {
  mkdir -p /tmp/hil/replay
  # The camera as the board says: 0.5 m up, pitched 15 deg down; f 40 px (80 deg across 64 px).
  hil-replay-floor --out /tmp/hil/replay --frames 150 --width 64 --height 48 --f-px 40 --baseline-m 0.12 \
    --height-m 0.5 --pitch-deg 15 || { echo "FAIL hil-replay-floor"; return 1; }
  cat >/tmp/hil/board.yaml <<'YAML'
name: hw-vcan0
description: the hardware composition on a replay camera and SocketCAN vcan0 (HIL)
camera:
  uri: "replay:/tmp/hil/replay"
  calibration: /tmp/hil/replay/calibration.yaml
  height_m: 0.5
  pitch_deg: 15
  x_m: 0.1
can:
  interface: vcan0
  protocol: odrive
  node_ids: [0, 1]
  watchdog_timeout_ms: 500   # TCG start-up, as lib/run_app.sh
gpio:
  estop: none                # no GPIO simulator in the VM's kernel: written down, logged at start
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
control:
  rate_hz: 10
map:
  size_m: [12, 6]
  origin_m: [-2, -3]
  save: false
goal:
  position_m: [8.0, 0.0]
run:
  time_limit_s: 6
YAML
  hil_candump vcan0
  stereonav-sim-odrive --can vcan0 --nodes 0,1 --step-ms 5 --watchdog-ms 500 >sim.log 2>&1 &
  HIL_PIDS="$HIL_PIDS $!"
  sleep 0.3
  stereonav run --board /tmp/hil/board.yaml --config /tmp/hil/config.yaml --record /tmp/hil/run.mcap >run.log 2>&1
  rc=$?
  hil_stop
  cat run.log
  cat sim.log
  echo "stereonav run exit status $rc"
  # The field-problem path: the recording of this hardware run (real clock, SocketCAN, the
  # controllers in another process) replayed on its inputs must send the same frames.
  stereonav replay /tmp/hil/run.mcap --record /tmp/hil/replay.mcap --json >replay.json 2>replay.log
  echo "stereonav replay exit status $? $(cat replay.json)"
  grep -q '"identical":true' replay.json || { tail -5 replay.log; echo "FAIL the replay of the hardware run differs"; }
  # 3: the time limit ended the run; 1: the board was refused; >= 128: a crash.
  [ "$rc" -eq 3 ] || echo "FAIL stereonav run exited $rc"
  grep -q 'camera started (replay /tmp/hil/replay' run.log || echo "FAIL the run did not use the replay camera"
  grep -q -e '-> RUNNING' run.log || echo "FAIL the app never drove"
  grep -q 'WARNING.*WITHOUT an e-stop' run.log || echo "FAIL no warning for the board's 'estop: none'"
  grep -q '^stereonav run: goal not reached on board hw-vcan0' run.log || echo "FAIL the run did not end through its own exit path"
  return 0
}

hil_check() {
  # Wheel limits (turns/s, turns/s^2) from the board: (v + omega * track / 2) / (2 pi r).
  hil-check-candump run_hw.candump --nodes 0,1 --rate-hz 10 --vmax 1.3927 --accel 1.5916 --max-step-ms 200 \
    --min-setpoints 30 --ends-stopped
}
