#!/usr/bin/env bash
# ctest package_consumer_builds_against_the_install: installs the `dev` component of this build
# into a temporary prefix, configures and builds tests/package/consumer against it with
# find_package(stereonav), and runs it. Arguments: the build directory, the consumer's source.
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" --component dev > "$tmp/install.log"
# Only what the package needs: headers and static libraries, no binaries of ours.
[[ -f "$tmp/prefix/lib/cmake/stereonav/stereonavConfig.cmake" ]] || { echo "FAIL: no stereonavConfig.cmake"; exit 1; }
[[ -f "$tmp/prefix/lib/cmake/stereonav/stereonavConfigVersion.cmake" ]] || { echo "FAIL: no version file"; exit 1; }
if [[ -e "$tmp/prefix/bin/stereonav" ]]; then echo "FAIL: the dev component installed the binary"; exit 1; fi
cmake -S "$src" -B "$tmp/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/configure.log" ||
  { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/build" > "$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
"$tmp/build/consumer" "$tmp/consumer.pcd"
