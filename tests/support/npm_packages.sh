# Sourced by the tests that use npm packages as real clients: npm_packages DIR PKG... installs the
# packages into DIR/node_modules once. Without node or npm, or when the install fails, the test is
# skipped (exit 77) outside CI and fails under CI=true (the shared-data rule).
npm_skip() {
  echo "SKIPPED: $*"
  [[ "${CI:-}" == "true" ]] && { echo "FAIL: required under CI"; exit 1; }
  exit 77
}
npm_packages() {
  local dir=$1
  shift
  command -v node >/dev/null && command -v npm >/dev/null || npm_skip "node or npm not found"
  mkdir -p "$dir"
  local missing=0 p
  for p in "$@"; do [[ -d $dir/node_modules/${p%@*} ]] || missing=1; done
  if [[ $missing == 1 ]]; then
    (cd "$dir" && timeout 300 npm install --no-audit --no-fund --silent "$@" >npm.log 2>&1) ||
      npm_skip "npm install $* failed: $(tail -3 "$dir/npm.log")"
  fi
}
