#!/usr/bin/env bash
# ctest (label scenario): `stereonav run --board sim --live 127.0.0.1:0` watched by two
# @foxglove/ws-protocol clients (live_view_test.mjs): one receives /map, /cmd_vel and /camera/left,
# one stops reading until the run ends. Then summary.json: both clients counted, messages dropped for the slow one,
# the goal still reached and nothing allocated in the loop (the network thread's allocations are
# counted apart, and there are some). npm installs the clients into the build tree once; without
# node/npm or when the install fails the test is skipped (exit 77) outside CI and fails under CI=true.
#   live_view_test.sh STEREONAV WORK_DIR
set -uo pipefail
bin=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../support/npm_packages.sh"
npm_packages "$work" @foxglove/ws-protocol@0 ws@8
rm -rf "$work/out"
"$bin" run --board sim --scenario default --live 127.0.0.1:0 --out "$work/out" > "$work/run.log" 2>&1 &
pid=$!
url=
for _ in $(seq 600); do
  url=$(grep -o "^live view: ws://[0-9.]*:[0-9]*" "$work/run.log" | sed 's/^live view: //')
  [[ -n $url ]] && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.1
done
[[ -n $url ]] || { tail -20 "$work/run.log"; echo "FAIL: no live view line"; kill $pid 2>/dev/null; exit 1; }
echo "live view at $url"
NODE_PATH=$work/node_modules node "$here/live_view_test.mjs" "$url" 640 480 > "$work/client.log" 2>&1 &
cpid=$!
wait $pid
run=$?
sleep 1
kill $cpid 2>/dev/null
wait $cpid
cat "$work/client.log"
grep -E "^live view" "$work/run.log"
grep -q "^FAIL" "$work/client.log" && { tail -20 "$work/run.log"; echo "FAIL: the client"; exit 1; }
grep -q "^ok: /" "$work/client.log" || { tail -20 "$work/run.log"; echo "FAIL: the client got not every topic"; exit 1; }
[[ $run == 0 ]] || { tail -20 "$work/run.log"; echo "FAIL: the run (exit $run)"; exit 1; }
node -e '
const s = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
const l = s.live, fail = (w) => { console.error("FAIL: " + w); process.exit(1); };
console.log(JSON.stringify(l), "heap_allocations_after_init", s.heap_allocations_after_init);
if (l.clients !== 2) fail(`live.clients ${l.clients}`);
if (!(l.messages_sent > 0)) fail("nothing sent");
if (!(l.messages_dropped > 0)) fail("no message dropped for the client that stopped reading");
if (!(l.allocations > 0)) fail("no allocation counted on the network thread (is it counted at all?)");
if (s.heap_allocations_after_init !== 0) fail(`heap allocations after init ${s.heap_allocations_after_init}`);
if (!s.reached) fail("goal not reached");
console.log("ok: summary.json live");
' "$work/out/summary.json"
