#!/usr/bin/env bash
# ctest deploy_dry_run: flash/deploy.sh --dry-run prints every step, in order, and runs none of them
# (ssh and scp are shadowed by stubs that fail the test if called).
set -euo pipefail
deploy=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for tool in ssh scp; do
  printf '#!/bin/sh\necho "%s was called" >&2\nexit 99\n' "$tool" > "$tmp/$tool"
  chmod +x "$tmp/$tool"
done
export PATH="$tmp:$PATH"
fail() { echo "FAIL: $*" >&2; echo "--- output:" >&2; cat "$tmp/out" >&2; exit 1; }

PATH="$tmp:$PATH" "$deploy" robot.local --dry-run --deb "$tmp/stereonav_0.1.0_arm64.deb" > "$tmp/out" 2>&1 \
  || fail "dry run exited non-zero"
expected=(
  "+ scp $tmp/stereonav_0.1.0_arm64.deb robot.local:/tmp/stereonav_0.1.0_arm64.deb"
  "+ ssh robot.local sudo sh -c 'dpkg -i /tmp/stereonav_0.1.0_arm64.deb || apt-get install -f -y'"
  "+ ssh robot.local sudo sh -c 'rm -f /tmp/stereonav_0.1.0_arm64.deb'"
  "+ ssh robot.local sudo sh -c 'systemctl daemon-reload && systemctl enable stereonav.service && systemctl restart stereonav.service'"
  "+ ssh robot.local sudo sh -c 'systemctl --no-pager status stereonav.service'"
)
mapfile -t steps < <(grep '^+ ' "$tmp/out")
[[ ${#steps[@]} -eq ${#expected[@]} ]] || fail "expected ${#expected[@]} steps, got ${#steps[@]}"
for i in "${!expected[@]}"; do
  [[ ${steps[$i]} == "${expected[$i]}" ]] || fail "step $((i + 1)): expected '${expected[$i]}', got '${steps[$i]}'"
done
grep -q "dry run" "$tmp/out" || fail "the output does not say it is a dry run"

# root@ targets need no sudo; SSH_OPTS reach both ssh and scp.
SSH_OPTS="-p 2222" "$deploy" root@robot.local --dry-run --deb "$tmp/x.deb" > "$tmp/out" 2>&1 || fail "root dry run"
grep -qxF "+ scp -p 2222 $tmp/x.deb root@robot.local:/tmp/x.deb" "$tmp/out" || fail "SSH_OPTS not passed to scp"
grep -qxF "+ ssh -p 2222 root@robot.local sh -c 'rm -f /tmp/x.deb'" "$tmp/out" || fail "root target still uses sudo"

# Usage errors: no target, unknown option; a real (not dry) run of a missing package.
if "$deploy" --dry-run > "$tmp/out" 2>&1; then fail "no TARGET accepted"; fi
if "$deploy" robot --bogus > "$tmp/out" 2>&1; then fail "unknown option accepted"; fi
if "$deploy" robot --deb "$tmp/missing.deb" > "$tmp/out" 2>&1; then fail "missing .deb accepted"; fi
grep -q "no such file" "$tmp/out" || fail "missing .deb not named"
echo "deploy dry run: all checks passed"
