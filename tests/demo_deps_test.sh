#!/usr/bin/env bash
# ctest make_demo_installs_only_what_the_demo_needs: `make demo` installs the --demo set and builds
# the stereonav target only; the --demo set has no HIL (qemu, kernel image, busybox), test or
# benchmark packages. Argument: the source directory.
set -euo pipefail
src=$1
fail() { echo "FAIL: $*" >&2; exit 1; }
demo=$(bash "$src/toolchains/install-deps.sh" --demo --list)
for p in $demo; do
  case "$p" in
    qemu* | linux-image* | busybox* | can-utils | cpio | libgtest* | libgmock* | libbenchmark* | libpcl* | clang* | aravis-tools)
      fail "the demo set installs $p" ;;
  esac
done
grep -qx 'libopencv-dev' <<< "$demo" || fail "the demo set lacks libopencv-dev (the binary needs it)"
recipe=$(make -n -C "$src" demo 2>/dev/null)
grep -q 'install-deps.sh --demo' <<< "$recipe" || fail "make demo does not install the --demo set: $recipe"
grep -q -- '--target stereonav' <<< "$recipe" || fail "make demo builds more than the stereonav target: $recipe"
if grep -qE 'install-deps.sh( |$)(--bench|--hil)?$' <<< "$recipe"; then fail "make demo installs the full set"; fi
echo "ok: make demo installs $(wc -w <<< "$demo") packages"
