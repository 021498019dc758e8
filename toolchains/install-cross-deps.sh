#!/usr/bin/env bash
# The host packages for cross-compiling to aarch64 (Jetson): install-deps.sh's --cross set.
exec "$(dirname "$0")/install-deps.sh" --cross
