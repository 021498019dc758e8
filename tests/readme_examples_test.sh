#!/usr/bin/env bash
# ctest readme_examples: the README's first example block (after the `readme-examples` marker)
# runs as written, in an empty directory, with the built binary as `stereonav`: every line must
# exit 0. Arguments: the README, the directory holding the stereonav binary.
set -euo pipefail
readme=$1
bindir=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
awk '/<!-- readme-examples/ { on = 1; next } on && /^```sh/ { inside = 1; next } inside && /^```/ { exit } inside' "$readme" > "$tmp/examples.sh"
n=$(grep -c . "$tmp/examples.sh" || true)
[[ "$n" -ge 5 ]] || { echo "FAIL: found $n example lines in $readme"; exit 1; }
cd "$tmp"
export PATH="$bindir:$PATH"
i=0
while IFS= read -r line; do
  [[ -z "$line" ]] && continue
  i=$((i + 1))
  echo "+ $line"
  if ! bash -c "set -eo pipefail; $line" > "out$i.log" 2>&1; then
    tail -20 "out$i.log"
    echo "FAIL: README example $i exited non-zero: $line"
    exit 1
  fi
done < examples.sh
echo "ok: $i README examples ran"
