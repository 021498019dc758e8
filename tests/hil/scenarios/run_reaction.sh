# Reaction time on a real SocketCAN bus: the unmodified `stereonav run --board <sim board on
# vcan0>` against stereonav-sim-odrive, 10 Hz; 3 s after t=0 a box appears across the room 1.2 m
# ahead of the robot (scenario event add_box_ahead) and the robot slows and turns away from it
# (stopping short of it is the sim scenario sudden_obstacle's check; the 64x48 camera here maps
# too little of the box to close the room). The app logs the capture of the first frame that shows the box and the
# reacting setpoint it sent, with CLOCK_REALTIME (the clock of candump's stamps); hil_check finds
# that setpoint on the bus and prints the reaction measured from the bus log's timestamps.
# Under TCG one cycle costs hundreds of ms of emulated float math (docs/hil.md), so the bound
# here (2 s) is loose: the number is reported, the goal is judged on real hardware and the sim.
HIL_PROGRAMS="stereonav-sim-odrive stereonav"
HIL_MEM_MB=1024
HIL_SMP=2
HIL_INCLUDE="lib/run_app.sh"

hil_inside() {
  hil_run_files 9 "events:
  - at_s: 3
    add_box_ahead: [1.2, 5.0, 0.4, 0.8]"
  hil_candump vcan0
  stereonav-sim-odrive --can vcan0 --nodes 0,1 --step-ms 5 --watchdog-ms 500 >sim.log 2>&1 &
  HIL_PIDS="$HIL_PIDS $!"
  sleep 0.3
  hil_run_app
  wait "$app"
  rc=$?
  sleep 0.3
  hil_stop
  cat run.log
  echo "stereonav run exit status $rc"
  # 0: it stopped at the closest reachable point; 3: the time limit; >= 128: a crash.
  [ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || echo "FAIL stereonav run exited $rc"
  return 0
}

hil_check() {
  local c s a0 a1
  c="$(sed -n 's/^reaction: obstacle .* comes into view in the way .*realtime=\([0-9.]*\).*/\1/p' run.log | head -1)"
  s="$(sed -n 's/^reaction: obstacle [0-9]*, .* sent at realtime=\([0-9.]*\).*/\1/p' run.log | head -1)"
  a0="$(sed -n 's/^reaction: obstacle [0-9]*, .*(axis \([-0-9.e+]*\) [-0-9.e+]* turns\/s).*/\1/p' run.log | head -1)"
  a1="$(sed -n 's/^reaction: obstacle [0-9]*, .*(axis [-0-9.e+]* \([-0-9.e+]*\) turns\/s).*/\1/p' run.log | head -1)"
  [[ -n "$c" && -n "$s" && -n "$a0" && -n "$a1" ]] || { echo "FAIL the run log lacks the reaction lines"; return 1; }
  hil-check-candump run_reaction.candump --nodes 0,1 --rate-hz 10 --vmax 1.3927 --accel 1.5916 --max-step-ms 200 \
    --min-setpoints 20 --reaction "$c,$s,$a0,$a1,2000" --ends-stopped
}
