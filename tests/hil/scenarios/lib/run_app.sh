# Shared by the `stereonav run` sim-board HIL scenarios (run_drive, run_safety, run_sigkill): the board, config and
# scenario files of the sim board on vcan0, and starting the app. A scenario names this file in
# HIL_INCLUDE; run_vm.sh puts it before the scenario in the VM.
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
  # The controllers' watchdog the app arms (RxSdo): under TCG one cycle of the app (the first
  # costmap/plan/TEB above all) took 250-430 ms, more than the 300 ms default (docs/hil.md); the
  # loop now sends a zero every cycle from the closed-loop request on, but a cycle is still long.
  watchdog_timeout_ms: 500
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
  mode: disparity   # ideal depth: these runs are about the bus, and TCG is slow enough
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
