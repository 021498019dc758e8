#!/usr/bin/env bash
# Installs the Debian 12 packages a fresh machine lacks for building and testing stereonav.
# Idempotent: installs only what is missing, and runs `apt-get update` only when it must.
#   toolchains/install-deps.sh          build + test packages
#   toolchains/install-deps.sh --bench  also the benchmark peer PCL
#   toolchains/install-deps.sh --fuzz   also clang and its libFuzzer runtime (make fuzz)
#   toolchains/install-deps.sh --cross  only the host packages for the aarch64 cross build:
#     g++-aarch64-linux-gnu (gcc 12, as the host's), qemu-user-static (ctest's emulator),
#     dpkg-dev (apt-get download / dpkg-deb for toolchains/make-sysroot.sh), file (checks)
set -euo pipefail

packages=(
  # build + unit tests
  cmake ninja-build g++ make pkg-config libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev zlib1g-dev libzstd-dev libboost-dev
  # stereo front end and camera backends
  libopencv-dev libaravis-dev aravis-tools libuvc-dev libusb-1.0-0-dev
  # GPIO backend
  libgpiod-dev
  # hardware-in-the-loop: a qemu VM with Debian's kernel (CAN modules), busybox, can-utils
  qemu-system-x86 linux-image-amd64 busybox-static can-utils iproute2 cpio
)
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(libpcl-dev)
elif [[ "${1:-}" == "--fuzz" ]]; then
  packages+=(clang libclang-rt-14-dev)
elif [[ "${1:-}" == "--cross" ]]; then
  packages=(g++-aarch64-linux-gnu qemu-user-static dpkg-dev file cmake ninja-build pkg-config)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
echo "deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
