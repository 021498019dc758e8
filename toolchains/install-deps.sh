#!/usr/bin/env bash
# Installs the Debian 12 packages a fresh machine lacks for building and testing stereonav.
# Idempotent: installs only what is missing, and runs `apt-get update` only when it must.
#   toolchains/install-deps.sh --demo   only what building the stereonav binary needs (make demo)
#   toolchains/install-deps.sh          build + test packages, the HIL VM's included (make test)
#   toolchains/install-deps.sh --hil    only the HIL VM's (qemu, Debian's kernel, busybox, can-utils)
#   toolchains/install-deps.sh --bench  build + test, and the benchmark peer PCL
#   toolchains/install-deps.sh --fuzz   build + test, and clang and its libFuzzer runtime (make fuzz)
#   toolchains/install-deps.sh SET --list  print the set's packages, install nothing
#   toolchains/install-deps.sh --cross  only the host packages for the aarch64 cross build:
#     g++-aarch64-linux-gnu (gcc 12, as the host's), qemu-user-static (ctest's emulator),
#     dpkg-dev (apt-get download / dpkg-deb for toolchains/make-sysroot.sh), file (checks)
# On a Jetson (JetPack 6 = Ubuntu 22.04) the --demo names are the same but libgpiod-dev, which
# JetPack ships as libgpiod-dev too; docs/deploy.md "Building on the Jetson".
set -euo pipefail

demo=(
  # the stereonav binary: compiler, CMake, Eigen, zlib/zstd (MCAP), OpenCV, the camera and GPIO backends
  cmake ninja-build g++ make pkg-config libeigen3-dev zlib1g-dev libzstd-dev libpng-dev libboost-dev
  libopencv-dev libaravis-dev libuvc-dev libusb-1.0-0-dev libturbojpeg0-dev libgpiod-dev
)
test_only=(
  # unit tests and benchmarks; aravis-tools (the fake GigE camera); systemd-analyze checks the unit
  libgtest-dev libgmock-dev libbenchmark-dev aravis-tools systemd
)
hil=(
  # hardware-in-the-loop: a qemu VM with Debian's kernel (CAN, vhci-hcd), busybox, can-utils;
  # usbip and udev for the USB camera scenarios
  qemu-system-x86 linux-image-amd64 busybox-static can-utils iproute2 cpio usbip udev
)
packages=("${demo[@]}" "${test_only[@]}" "${hil[@]}")
case "${1:-}" in
  --demo) packages=("${demo[@]}") ;;
  --hil) packages=("${hil[@]}") ;;
  --bench) packages+=(libpcl-dev) ;;
  --fuzz) packages+=(clang libclang-rt-14-dev) ;;
  --cross) packages=(g++-aarch64-linux-gnu qemu-user-static dpkg-dev file cmake ninja-build pkg-config) ;;
  "" | --list) ;;
  *) echo "deps: unknown option '$1' (--demo, --hil, --bench, --fuzz, --cross)" >&2; exit 2 ;;
esac

# --list after the set: print the set's packages and install nothing (tests check the sets).
if [[ "${2:-}" == "--list" || "${1:-}" == "--list" ]]; then
  printf '%s\n' "${packages[@]}"
  exit 0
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
