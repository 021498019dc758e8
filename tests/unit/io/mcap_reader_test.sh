#!/usr/bin/env bash
# ctest: stereonav's MCAP writer read by the @mcap/core npm package (a real reader, not ours).
# Installs @mcap/core and fzstd (a zstd decoder) with npm into the build tree once. Without node
# or npm, or when the install fails, the test is skipped with a message (exit 77) outside CI and
# fails under CI=true.
#   mcap_reader_test.sh MCAP_SAMPLE_BINARY WORK_DIR
set -uo pipefail
sample=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
skip() {
  echo "SKIPPED: $*"
  [[ "${CI:-}" == "true" ]] && { echo "FAIL: required under CI"; exit 1; }
  exit 77
}
command -v node >/dev/null && command -v npm >/dev/null || skip "node or npm not found"
mkdir -p "$work"
if [[ ! -d $work/node_modules/@mcap/core || ! -d $work/node_modules/fzstd ]]; then
  (cd "$work" && timeout 300 npm install --no-audit --no-fund --silent @mcap/core@2 fzstd@0.1 >npm.log 2>&1) ||
    skip "npm install @mcap/core fzstd failed: $(tail -3 "$work/npm.log")"
fi
"$sample" "$work/sample.mcap" || exit 1
NODE_PATH=$work/node_modules node "$here/mcap_reader_test.mjs" "$work/sample.mcap"
