#!/usr/bin/env bash
# ctest systemd_can_generator_and_run_rotation: stereonav-can-generator makes stereonav.service want
# the CAN unit of the board's can.interface (not a hard-coded can0), and stereonav-rotate-runs keeps
# the last KEEP runs' outputs, newest in 0. Argument: the flash/ directory.
set -euo pipefail
flash=$1
gen=$flash/systemd/stereonav-can-generator
rot=$flash/stereonav-rotate-runs
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

drop_in() {  # board text -> the generated drop-in's Wants= line
  printf '%b' "$1" > "$tmp/board.yaml"
  rm -rf "$tmp/gen"
  STEREONAV_BOARD_FILE=$tmp/board.yaml "$gen" "$tmp/gen" "$tmp/early" "$tmp/late"
  grep '^Wants=' "$tmp/gen/stereonav.service.d/50-can-interface.conf"
}
[[ $(drop_in 'name: r\ncan:\n  protocol: odrive\n  interface: can1\n') == "Wants=stereonav-can@can1.service" ]] || fail "can1 not taken"
[[ $(drop_in 'name: r\ncan:\n  interface: "can2"   # quoted, commented\n') == "Wants=stereonav-can@can2.service" ]] || fail "quoted can2 not taken"
# Another section's `interface:` is not the CAN one; no can.interface: the default can0.
[[ $(drop_in 'name: r\ngpio:\n  interface: can7\ncan:\n  protocol: odrive\n') == "Wants=stereonav-can@can0.service" ]] || fail "default can0 not taken"
# A name that is not an interface name (a unit-file injection, too long) falls back to can0.
[[ $(drop_in 'can:\n  interface: "can0.service\\nExecStart=/bin/x"\n') == "Wants=stereonav-can@can0.service" ]] || fail "bad name not refused"
[[ $(drop_in 'can:\n  interface: abcdefghijklmnopq\n') == "Wants=stereonav-can@can0.service" ]] || fail "long name not refused"
grep -q '^After=stereonav-can@can0.service' "$tmp/gen/stereonav.service.d/50-can-interface.conf" || fail "no After="
# The unit itself names no CAN instance: the generator does.
if grep -q 'stereonav-can@can' "$flash/systemd/stereonav.service"; then fail "stereonav.service hard-codes a CAN interface"; fi
if command -v systemd-analyze > /dev/null 2>&1; then
  out=$(systemd-analyze verify --man=no "$tmp/gen/stereonav.service.d/50-can-interface.conf" 2>&1 || true)
  if grep -q "Unknown\|Failed to parse" <<< "$out"; then fail "drop-in: $out"; fi
fi

# Rotation: five runs with KEEP=3 leave the last three, newest in 0.
for k in 1 2 3 4 5; do
  "$rot" "$tmp/runs" 3
  [[ -d "$tmp/runs/0" && -z "$(ls -A "$tmp/runs/0")" ]] || fail "run $k: runs/0 not a fresh empty directory"
  echo "run$k" > "$tmp/runs/0/summary.json"
done
[[ "$(ls "$tmp/runs" | tr '\n' ' ')" == "0 1 2 " ]] || fail "kept: $(ls "$tmp/runs")"
[[ "$(cat "$tmp/runs/0/summary.json") $(cat "$tmp/runs/1/summary.json") $(cat "$tmp/runs/2/summary.json")" == "run5 run4 run3" ]] || fail "order"
"$rot" "$tmp/runs" 1
[[ "$(ls "$tmp/runs" | tr '\n' ' ')" == "0 " ]] || fail "KEEP=1 kept $(ls "$tmp/runs")"
if "$rot" "$tmp/runs" x 2> /dev/null; then fail "KEEP=x accepted"; fi
# The unit runs it before each start and gives the run that directory as --out.
grep -q '^ExecStartPre=/usr/lib/stereonav/stereonav-rotate-runs /var/lib/stereonav/runs ' "$flash/systemd/stereonav.service" || fail "no rotation in the unit"
grep -q '^ExecStart=.* --out /var/lib/stereonav/runs/0 ' "$flash/systemd/stereonav.service" || fail "no --out in the unit"
echo "ok: generator and rotation"
