#!/usr/bin/env bash
# ctest systemd_unit_fault_is_terminal: the service unit's restart policy, state directory and
# hardening. FAULT (exit 3) is terminal: systemd must not restart it; other failures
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
# A bad config (exit 78, EX_CONFIG) is not retried: `run` exits 78 on one (docs/app.md).
has 'RestartPreventExitStatus=78'
has 'StateDirectory=stereonav'
# The shipped config's goal socket (the only way to `rearm` a latched start) lives in /run/stereonav.
has 'RuntimeDirectory=stereonav'
has 'RuntimeDirectoryMode=0750'
if [[ -n "${2:-}" ]]; then
  grep -qE '^[[:space:]]+socket:[[:space:]]+/run/stereonav/' "$2" || fail "$2 configures no goal.socket in /run/stereonav"
fi
# Stop signals end the run the controlled way (zero, idle, outputs, exit 0): keep systemd's SIGTERM.
if grep -q '^KillSignal=' <<< "$service"; then
  grep -qx 'KillSignal=SIGTERM' <<< "$service" || fail "KillSignal other than SIGTERM"
fi
# Exit 0 after a stop signal must not count as a failure to restart from.
if grep -q '^SuccessExitStatus=.*\b3\b' <<< "$service"; then fail "exit 3 (FAULT) declared a success"; fi
# What the robot needs must stay open under the hardening (docs/deploy.md "Hardening").
grep -q '^RestrictAddressFamilies=.*AF_CAN' <<< "$service" || fail "RestrictAddressFamilies= without AF_CAN: SocketCAN refused"
grep -q '^RestrictAddressFamilies=.*AF_INET ' <<< "$service" || fail "RestrictAddressFamilies= without AF_INET: GigE refused"
grep -q '^DeviceAllow=char-usb_device rw' <<< "$service" || fail "no DeviceAllow for USB cameras"
grep -q '^DeviceAllow=char-gpiochip rw' <<< "$service" || fail "no DeviceAllow for the e-stop's gpiochip"
if grep -q '^RestrictRealtime=yes' <<< "$service"; then fail "RestrictRealtime=yes: realtime.priority (SCHED_FIFO) refused"; fi
if grep -q '^PrivateUsers=yes' <<< "$service"; then fail "PrivateUsers=yes: the device groups (video, plugdev, gpio) stop working"; fi
# systemd-analyze comes with the systemd package (toolchains/install-deps.sh installs it for tests).
command -v systemd-analyze > /dev/null 2>&1 || fail "systemd-analyze not found (apt-get install systemd)"
# Syntax only (the binary and user do not exist here); unknown keys are reported as warnings.
out=$(systemd-analyze verify --man=no "$unit" 2>&1 || true)
if grep -q "Unknown key\|Unknown section\|Failed to parse\|Unknown\|Invalid" <<< "$out"; then fail "systemd-analyze verify: $out"; fi
# The exposure score systemd computes for the unit file itself (no running service needed).
sec=$(systemd-analyze security --offline=yes --no-pager "$unit" 2>&1 || true)
score=$(sed -n 's/.*Overall exposure level for [^:]*: \([0-9.]*\).*/\1/p' <<< "$sec")
[[ -n "$score" ]] || fail "systemd-analyze security printed no exposure level: $sec"
awk -v s="$score" 'BEGIN { exit !(s <= 4.5) }' || fail "systemd-analyze security exposure $score > 4.5"
echo "systemd-analyze security --offline=yes: exposure $score"
echo "ok: $unit"
