#!/usr/bin/env bash
# ctest: stereonav's MCAP writer read by the @mcap/core npm package (a real reader, not ours).
# Installs @mcap/core and fzstd (a zstd decoder) with npm into the build tree once. Without node
# or npm, or when the install fails, the test is skipped with a message (exit 77) outside CI and
# fails under CI=true.
#   mcap_reader_test.sh MCAP_SAMPLE_BINARY WORK_DIR
set -uo pipefail
sample=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../../support/npm_packages.sh"
npm_packages "$work" @mcap/core@2 fzstd@0.1
"$sample" "$work/sample.mcap" || exit 1
NODE_PATH=$work/node_modules node "$here/mcap_reader_test.mjs" "$work/sample.mcap"
