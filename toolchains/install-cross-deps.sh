#!/usr/bin/env bash
# Installs the host packages for cross-compiling stereonav to aarch64 (Jetson) and running the
# cross-built tests under emulation. Idempotent, like install-deps.sh: installs only what is missing.
#   g++-aarch64-linux-gnu  the cross compiler (gcc 12, as the host's)
#   qemu-user-static       qemu-aarch64-static, ctest's CMAKE_CROSSCOMPILING_EMULATOR
#   dpkg-dev               dpkg-deb, apt-get download for toolchains/make-sysroot.sh; file for checks
set -euo pipefail

packages=(g++-aarch64-linux-gnu qemu-user-static dpkg-dev file cmake ninja-build pkg-config)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "cross deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "cross deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
echo "cross deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
