#!/usr/bin/env bash
# ctest (label scenario): `stereonav run --board sim --record` and the file read back by real
# clients (@mcap/core's indexed reader, Foxglove's JSON schemas; recorded_run_test.mjs); then
# `stereonav replay --record` of it, whose /cmd_vel must equal the run's message by message. npm
# installs them into the build tree once; without node/npm or when the install fails the test is
# skipped (exit 77) outside CI and fails under CI=true.
#   recorded_run_test.sh STEREONAV WORK_DIR
set -uo pipefail
bin=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../support/npm_packages.sh"
npm_packages "$work" @mcap/core@2 fzstd@0.1 @foxglove/schemas@1
rm -rf "$work/out"
"$bin" run --board sim --scenario default --out "$work/out" --record "$work/out/run.mcap" \
  > "$work/run.log" 2>&1 || { tail -20 "$work/run.log"; echo "FAIL: the run"; exit 1; }
grep -E "^recording" "$work/run.log"
"$bin" replay "$work/out/run.mcap" --record "$work/out/replay.mcap" --out "$work/out/replay" --json \
  > "$work/replay.json" 2> "$work/replay.log" || { tail -20 "$work/replay.log"; cat "$work/replay.json"; echo "FAIL: the replay"; exit 1; }
cat "$work/replay.json"
NODE_PATH=$work/node_modules node "$here/recorded_run_test.mjs" "$work/out/run.mcap" "$work/out/summary.json" \
  "$work/out/replay.mcap" || exit 1
rm -f "$work/out/run.mcap" "$work/out/replay.mcap"  # 2 x ~180 MB
