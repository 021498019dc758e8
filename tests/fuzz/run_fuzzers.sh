#!/usr/bin/env bash
# Runs every libFuzzer target for SECONDS each, or with RUNS for that many inputs from seed 1 (CI:
# the same inputs every time, so a finding is reproducible and a green run is not luck; the
# calibration target, ~400 inputs/s through OpenCV's parser and a file, gets RUNS / 20)
# (`make fuzz`; docs/design.md "Fuzzing"). Each starts
# from the seeds in tests/fuzz/corpus/<target>/ plus what earlier runs kept in BUILD/corpus/<target>/
# (the repository's seeds are never written). A crash, a sanitizer report, a leak or a timeout
# fails the run; the input that did it is left in BUILD/artifacts/ and named in the output.
#   tests/fuzz/run_fuzzers.sh BUILD_DIR SECONDS [RUNS]
set -uo pipefail
build=$1 seconds=$2 runs=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
status=0
for target in map_formats_fuzz pcd_fuzz can_decoders_fuzz config_files_fuzz calibration_fuzz socketcan_frame_fuzz; do
  bin=$build/tests/fuzz/$target
  [[ -x $bin ]] || { echo "fuzz: $bin not built"; exit 1; }
  corpus=$build/corpus/$target
  mkdir -p "$corpus" "$build/artifacts"
  case $target in can_decoders_fuzz | socketcan_frame_fuzz) max_len=4096 ;; *) max_len=65536 ;; esac
  if [[ -n $runs ]]; then
    n=$runs
    [[ $target == calibration_fuzz ]] && n=$((runs / 20))
    limit=(-runs="$n" -seed=1)
    echo "fuzz: $target for $n inputs from seed 1 (seeds: tests/fuzz/corpus/$target)"
  else
    limit=(-max_total_time="$seconds")
    echo "fuzz: $target for ${seconds}s (seeds: tests/fuzz/corpus/$target)"
  fi
  if ! "$bin" "${limit[@]}" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$build/artifacts/$target-" "$corpus" "$here/corpus/$target" > "$build/$target.log" 2>&1; then
    status=1
    echo "fuzz: $target FAILED; the last lines of $build/$target.log:"
    tail -40 "$build/$target.log"
    ls -1 "$build/artifacts" | sed "s|^|  artifact: $build/artifacts/|"
  else
    grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb" "$build/$target.log" | tr '\n' ' '
    echo "corpus $(ls "$corpus" | wc -l) inputs"
  fi
done
exit $status
