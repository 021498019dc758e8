#!/usr/bin/env bash
# The candump checker must reject what it is there to catch: hand-written logs, one fault each.
#   test_check_candump.sh PATH/TO/hil-check-candump WORKDIR
set -uo pipefail
checker="$1"; dir="$2"; mkdir -p "$dir"; failures=0
# float32 little-endian payloads of the velocities used below
ramp=(00000000 0AD7A33C 0AD7233D 8FC2753D 0AD7A33D CDCCCC3D 8FC2F53D 295C0F3E 0AD7233E EC51383E CDCC4C3E AE47613E 8FC2753E B81E853E 295C8F3E 9A99993E)
steep=(00000000 AF25643D AF25E43D 431C2B3E AF25643E 8D978E3E 431CAB3E F9A0C73E AF25E43E 3255003F 8D970E3F E8D91C3F 431C2B3F 9E5E393F F9A0473F 54E3553F)  # 0.0557 per step: 2x accel
half=0000003F two=00000040 nan=0000C07F

# A good log: both nodes put in velocity control and closed loop, heartbeats in state 8, then a
# ramp of Set_Input_Vel at 50 Hz (0.02 turns/s per 20 ms). $1: heartbeats until (ms after 10 s);
# $2: the name of the ramp array (default ramp).
good_log() {
  local hb_until="$1" t
  local -n r="${2:-ramp}"
  echo "(10.000000) vcan0 00B#0200000002000000"; echo "(10.000100) vcan0 02B#0200000002000000"
  echo "(10.000200) vcan0 007#08000000";         echo "(10.000300) vcan0 027#08000000"
  for i in $(seq 0 20); do
    t=$(printf '%d.%06d' $((10 + (i * 100000) / 1000000)) $(((i * 100000) % 1000000)))
    if (( i * 100 <= hb_until )); then
      echo "($t) vcan0 001#0000000008000000"; echo "($t) vcan0 021#0000000008000000"
    fi
  done
  for i in $(seq 0 15); do
    t=$(printf '10.%06d' $((50000 + i * 20000)))
    echo "($t) vcan0 00D#${r[$i]}00000000"; echo "($t) vcan0 02D#${r[$i]}00000000"
  done
}
expect() {  # expect NAME pass|FAIL-LINE LOG-FILE ARGS...
  local name="$1" want="$2" log="$3"; shift 3
  out="$("$checker" "$log" --nodes 0,1 "$@")"; rc=$?
  if [[ "$want" == pass ]]; then
    [[ $rc -eq 0 ]] && echo "PASS $name" || { echo "FAIL $name: checker rejected a good log"; echo "$out"; failures=$((failures+1)); }
  else
    if [[ $rc -ne 0 ]] && grep -q "^FAIL $want" <<<"$out"; then echo "PASS $name"
    else echo "FAIL $name: expected 'FAIL $want'"; echo "$out"; failures=$((failures+1)); fi
  fi
}
limits=(--vmax 1.39 --accel 1.39 --rate-hz 50)
good_log 2000 | sort -s -k1,1 >"$dir/good.candump"
expect good_log_passes pass "$dir/good.candump" "${limits[@]}"
sed 's/^\(.10\.150000. vcan0 00D#\)[0-9A-F]\{8\}/\1'"$nan"'/' "$dir/good.candump" >"$dir/nan.candump"
expect nan_setpoint node0_setpoints_finite "$dir/nan.candump" "${limits[@]}"
sed 's/^\(.10\.150000. vcan0 02D#\)[0-9A-F]\{8\}/\1'"$half"'/' "$dir/good.candump" >"$dir/jump.candump"
expect setpoint_jump node1_setpoints_within_accel "$dir/jump.candump" "${limits[@]}"
sed 's/^\(.10\.250000. vcan0 00D#\)[0-9A-F]\{8\}/\1'"$two"'/' "$dir/good.candump" >"$dir/fast.candump"
expect over_vmax node0_setpoints_within_vmax "$dir/fast.candump" "${limits[@]}"
good_log 2000 steep | sort -s -k1,1 >"$dir/steep.candump"   # each step within the step slack
expect ramp_twice_accel node0_ramp_within_accel "$dir/steep.candump" "${limits[@]}"
grep -v ' 007#' "$dir/good.candump" >"$dir/no_closed_loop.candump"
expect no_closed_loop_request node0_closed_loop_requested "$dir/no_closed_loop.candump" "${limits[@]}"
sed 's/^\((10\.0[0-9]*) vcan0 021#\)00000000080/\100000000010/' "$dir/good.candump" >"$dir/early.candump"
expect motion_before_closed_loop node1_moves_only_after_closed_loop "$dir/early.candump" "${limits[@]}"
awk '/ 00D#/ { if (c++ % 2) next } { print }' "$dir/good.candump" >"$dir/slow.candump"
expect setpoints_below_rate node0_setpoints_at_control_rate "$dir/slow.candump" "${limits[@]}"
good_log 0 | sort -s -k1,1 >"$dir/lost.candump"   # heartbeats stop at 10.0 s; ramp goes on to 10.35 s
echo "(11.000000) vcan0 00D#0000000000000000" >>"$dir/lost.candump"
expect motion_after_heartbeat_loss no_motion_after_heartbeat_loss "$dir/lost.candump" "${limits[@]}" --silence-ms 100
# Silence is not a stop: within the deadline (10.0 + 0.35 + 2 * 0.02 + 0.025 s: the cycle after the last
# that may move) a zero or an IDLE request must reach each node. lost.candump has only a zero to node 0 at 11.0 s (too late) and none to node 1.
expect silence_after_heartbeat_loss node0_stopped_on_bus_after_heartbeat_loss "$dir/lost.candump" "${limits[@]}" --silence-ms 350
{ cat "$dir/lost.candump"; echo "(10.370000) vcan0 00D#0000000000000000"; echo "(10.370000) vcan0 02D#0000000000000000"; } |
  sort -s -k1,1 >"$dir/lost_zero.candump"
{ cat "$dir/lost.candump"; echo "(10.370000) vcan0 007#01000000"; echo "(10.370000) vcan0 027#01000000"; } |
  sort -s -k1,1 >"$dir/lost_idle.candump"
expect motion_within_timeout_is_fine pass "$dir/lost_zero.candump" "${limits[@]}" --silence-ms 350
expect idle_after_heartbeat_loss_is_a_stop pass "$dir/lost_idle.candump" "${limits[@]}" --silence-ms 350
# A garbage window: nonsense inside it (a NaN setpoint, a random frame on the markers' id) is left
# out; the same NaN after the end marker is not.
window() {
  { cat "$dir/good.candump"; echo "(10.095000) vcan0 7FF#48494C4742454731"; echo "(10.096000) vcan0 7FF#B982B353F1"
    echo "(10.097000) vcan0 00D#${nan}00000000"; echo "(10.098000) vcan0 7FF#48494C47454E4431"; echo "$1"; } | sort -s -k1,1
}
window "" >"$dir/window.candump"
expect garbage_inside_window_ignored pass "$dir/window.candump" "${limits[@]}" --window-id 7FF
window "(10.099000) vcan0 00D#${nan}00000000" >"$dir/after_window.candump"
expect nan_after_window node0_setpoints_finite "$dir/after_window.candump" "${limits[@]}" --window-id 7FF
# A stop mid-ramp: the setpoints from index k on are zero (stopK). E-stop at 10.205 s: the first
# setpoint after it (10.21 s, index 8) must be zero. Camera's last frame at 10.10 s, stale after
# 100 ms: no motion after 10.10 + 0.10 + one period (20 ms) + 10 ms = 10.23 s.
stop_at() { local -n out="$1"; out=("${ramp[@]:0:$2}"); while ((${#out[@]} < 16)); do out+=(00000000); done; }
stop_at stop8 8; stop_at stop9 9; stop_at stop11 11
good_log 2000 stop8 | sort -s -k1,1 >"$dir/stop8.candump"
good_log 2000 stop9 | sort -s -k1,1 >"$dir/stop9.candump"
good_log 2000 stop11 | sort -s -k1,1 >"$dir/stop11.candump"
expect estop_zero_same_cycle pass "$dir/stop8.candump" "${limits[@]}" --estop 10.205,10.4
expect estop_one_cycle_late node0_zero_same_cycle_after_estop "$dir/stop9.candump" "${limits[@]}" --estop 10.205,10.4
expect camera_stop_in_time pass "$dir/stop8.candump" "${limits[@]}" --camera-stop 10.10,10.4 --stale-ms 100
expect camera_stop_too_late zero_after_camera_stop "$dir/stop11.candump" "${limits[@]}" --camera-stop 10.10,10.4 --stale-ms 100
# E-stop latch: released at 10.23 s, re-armed at 10.275 s. `held`: zero from index 8 (10.21 s) to
# 11, moving again from index 12 (10.29 s, after the re-arm); `early`: moving again from index 10
# (10.25 s): after the release but before the re-arm.
held=("${ramp[@]:0:8}" 00000000 00000000 00000000 00000000 "${ramp[@]:1:4}")
early=("${ramp[@]:0:8}" 00000000 00000000 "${ramp[@]:1:6}")
good_log 2000 held | sort -s -k1,1 >"$dir/held.candump"
good_log 2000 early | sort -s -k1,1 >"$dir/early_resume.candump"
expect estop_held_until_rearm pass "$dir/held.candump" "${limits[@]}" --estop 10.205,10.23,10.275
expect motion_after_release_before_rearm node0_held_until_rearm "$dir/early_resume.candump" "${limits[@]}" --estop 10.205,10.23,10.275
expect no_motion_after_rearm moving_after_rearm "$dir/stop8.candump" "${limits[@]}" --estop 10.205,10.23,10.275
# The last velocity on the bus: zero (stop8) passes; the ramp's 0.3 turns/s (good) fails; with a
# garbage window after the last setpoint, a random Set_Input_Vel may be what the controller kept.
expect last_setpoint_zero pass "$dir/stop8.candump" "${limits[@]}" --ends-stopped
expect last_setpoint_nonzero node0_last_setpoint_zero "$dir/good.candump" "${limits[@]}" --ends-stopped
{ cat "$dir/stop8.candump"; echo "(10.360000) vcan0 7FF#48494C4742454731"; echo "(10.370000) vcan0 00D#${two}00000000"
  echo "(10.380000) vcan0 7FF#48494C47454E4431"; } | sort -s -k1,1 >"$dir/garbage_last.candump"
expect garbage_last_on_bus node0_last_setpoint_zero "$dir/garbage_last.candump" "${limits[@]}" --window-id 7FF --ends-stopped
# The driver faulted during a burst (moving until 10.35 s) and went quiet: its zero and IDLE inside
# the window (or just before it) are the stop, random Set_Input_Vel around them are not; without
# them it fails.
burst_fault() {  # $1: stop|quiet|stop_before
  cat "$dir/good.candump"
  if [[ $1 == stop_before ]]; then
    echo "(10.355000) vcan0 00D#0000000000000000"; echo "(10.355100) vcan0 02D#0000000000000000"
    echo "(10.355200) vcan0 007#01000000"; echo "(10.355300) vcan0 027#01000000"
  fi
  echo "(10.360000) vcan0 7FF#48494C4742454731"; echo "(10.365000) vcan0 00D#${two}00000000"
  if [[ $1 == stop ]]; then
    echo "(10.370000) vcan0 00D#0000000000000000"; echo "(10.370100) vcan0 02D#0000000000000000"
    echo "(10.370200) vcan0 007#01000000"; echo "(10.370300) vcan0 027#01000000"
  fi
  echo "(10.380000) vcan0 02D#${two}00000000"; echo "(10.400000) vcan0 7FF#48494C47454E4431"
}
burst_fault stop | sort -s -k1,1 >"$dir/burst_stop.candump"
burst_fault quiet | sort -s -k1,1 >"$dir/burst_quiet.candump"
burst_fault stop_before | sort -s -k1,1 >"$dir/burst_stop_before.candump"
expect stop_before_garbage_window pass "$dir/burst_stop_before.candump" "${limits[@]}" --window-id 7FF --garbage-may-fault --ends-stopped
expect stop_inside_garbage_window pass "$dir/burst_stop.candump" "${limits[@]}" --window-id 7FF --garbage-may-fault --ends-stopped
expect quiet_inside_garbage_window node0_last_setpoint_zero "$dir/burst_quiet.candump" "${limits[@]}" --window-id 7FF --garbage-may-fault --ends-stopped
# The app killed after its last setpoint (0.3 turns/s at 10.35 s); a 100 ms controller watchdog:
# encoder estimates every 10 ms, velocity 0 from 10.46 s and heartbeats IDLE with the watchdog bit
# from 10.5 s (`watchdog`), the same stop 140 ms later, past 100 ms + 4 slack (`late`), or the
# wheels turning on and heartbeats in closed loop (`runaway`).
kill_log() {  # $1: watchdog|late|runaway
  local t v hb
  good_log 400
  for i in $(seq 5 120); do
    t=$(printf '%d.%06d' $((10 + i / 100)) $(((i % 100) * 10000)))
    v=9A99993E; [[ ($1 == watchdog && $i -gt 45) || ($1 == late && $i -gt 59) ]] && v=00000000
    echo "($t) vcan0 009#00000000$v"; echo "($t) vcan0 029#00000000$v"
  done
  for i in $(seq 5 12); do
    hb=0000000008000000; [[ $1 == watchdog || ($1 == late && $i -gt 6) ]] && hb=0000000101000000
    t=$(printf '%d.%06d' $((10 + i / 10)) $(((i % 10) * 100000)))
    echo "($t) vcan0 001#$hb"; echo "($t) vcan0 021#$hb"
  done
}
kill_log watchdog | sort -s -k1,1 >"$dir/kill_watchdog.candump"
kill_log runaway | sort -s -k1,1 >"$dir/kill_runaway.candump"
kill_log late | sort -s -k1,1 >"$dir/kill_late.candump"
expect watchdog_stops_wheels pass "$dir/kill_watchdog.candump" "${limits[@]}" --watchdog-stop 100
expect wheels_run_on_after_kill node0_watchdog_stopped_wheel "$dir/kill_runaway.candump" "${limits[@]}" --watchdog-stop 100
expect watchdog_stop_too_late node0_watchdog_stopped_wheel "$dir/kill_late.candump" "${limits[@]}" --watchdog-stop 100
# The same late stop (250 ms) is in time for a 500 ms watchdog, but not when the app armed 100 ms
# over RxSdo (write, endpoint 200 = 0x00C8, 0.1f): the armed timeout is the one that counts.
expect late_stop_within_500ms_watchdog pass "$dir/kill_late.candump" "${limits[@]}" --watchdog-stop 500
{ cat "$dir/kill_late.candump"; echo "(10.001000) vcan0 004#01C80000CDCCCC3D"; echo "(10.001100) vcan0 024#01C80000CDCCCC3D"; } |
  sort -s -k1,1 >"$dir/kill_late_armed.candump"
expect armed_watchdog_counts node0_watchdog_stopped_wheel "$dir/kill_late_armed.candump" "${limits[@]}" --watchdog-stop 500
expect watchdog_stop_needs_motion app_killed_while_driving "$dir/stop8.candump" "${limits[@]}" --watchdog-stop 100
exit $((failures > 0))
