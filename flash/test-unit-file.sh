#!/usr/bin/env bash
# ctest systemd_unit_fault_is_terminal: the service unit's restart policy and state directory as
# issue 15 wants them. FAULT (exit 3) is terminal: systemd must not restart it; other failures
# (a crash, the watchdog's abort) restart, and the app then starts with the e-stop latched because
# the state directory (StateDirectory= -> $STATE_DIRECTORY) still holds its `running` marker.
set -euo pipefail
unit=$1
fail() { echo "FAIL: $unit: $*" >&2; exit 1; }
# The [Service] section's lines, comments dropped.
service=$(awk '/^\[/{s=($0=="[Service]")} s && !/^[[:space:]]*#/' "$unit")
has() { grep -qx "$1" <<< "$service" || fail "[Service] has no line '$1'"; }
has 'Restart=on-failure'
has 'RestartPreventExitStatus=3'
has 'StateDirectory=stereonav'
# The shipped config's goal socket (the only way to `rearm` a latched start) lives in /run/stereonav.
has 'RuntimeDirectory=stereonav'
if [[ -n "${2:-}" ]]; then
  grep -qE '^[[:space:]]+socket:[[:space:]]+/run/stereonav/' "$2" || fail "$2 configures no goal.socket in /run/stereonav"
fi
# Stop signals end the run the controlled way (zero, idle, outputs, exit 0): keep systemd's SIGTERM.
if grep -q '^KillSignal=' <<< "$service"; then
  grep -qx 'KillSignal=SIGTERM' <<< "$service" || fail "KillSignal other than SIGTERM"
fi
# Exit 0 after a stop signal must not count as a failure to restart from.
if grep -q '^SuccessExitStatus=.*\b3\b' <<< "$service"; then fail "exit 3 (FAULT) declared a success"; fi
if command -v systemd-analyze > /dev/null 2>&1; then
  # Syntax only (the binary and user do not exist here); unknown keys are reported as warnings.
  out=$(systemd-analyze verify --man=no "$unit" 2>&1 || true)
  if grep -q "Unknown key\|Unknown section\|Failed to parse" <<< "$out"; then fail "systemd-analyze: $out"; fi
fi
echo "ok: $unit"
