#!/usr/bin/env bash
# Hardware-in-the-loop on a real SocketCAN bus: builds a qemu VM's initramfs on the fly (busybox,
# iproute2, can-utils, the CAN modules of the installed Debian kernel, our programs with their shared
# libraries), boots it under TCG, runs one scenario inside with vcan0 up, and brings its results back
# through a raw second disk (a tar archive written by the guest). Nothing prebuilt is committed.
#
#   run_vm.sh --scenario FILE --work DIR [--logs DIR] [--program NAME=PATH ...] [--timeout S]
#
# FILE is a shell file defining (see tests/hil/scenarios/ and docs/hil.md):
#   HIL_PROGRAMS="a b"   our programs it needs inside the VM (NAMEs given with --program)
#   HIL_INCLUDE="lib/x.sh"  optional: helper files beside it, shared with other scenarios
#   HIL_MODULES="vhci-hcd"  optional: more kernel modules to load (with their dependencies)
#   HIL_TOOLS="usbip:usbip"  optional: more host tools to copy in, as NAME:DEBIAN-PACKAGE
#   hil_inside()         run inside the VM by busybox sh, in /results (helpers: hil_candump,
#                        hil_garbage_burst, hil_stop)
#   hil_check()          run on the host after the VM, in DIR/results, PATH has every --program's dir
# The scenario's candump logs (/results/<name>.candump) are copied into --logs (default: DIR/..).
# Exit status 0 only if the VM ran the scenario to its end, hil_inside returned 0, no line of it
# starts with FAIL, and hil_check returned 0. Missing qemu or kernel: a clear message and exit 1.
set -euo pipefail

scenario="" work="" logs="" timeout_s=150
declare -A programs=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --scenario) scenario="$2"; shift 2 ;;
    --work) work="$(realpath -m "$2")"; shift 2 ;;
    --program) programs["${2%%=*}"]="$(realpath -m "${2#*=}")"; shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --logs) logs="$2"; shift 2 ;;
    *) echo "run_vm.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -n "$scenario" && -n "$work" ]] || { echo "usage: run_vm.sh --scenario FILE --work DIR [--program NAME=PATH]..." >&2; exit 2; }
name="$(basename "$scenario" .sh)"
logs="${logs:-$(dirname "$work")}"
fail() { echo "HIL $name: FAIL: $*" >&2; exit 1; }
need_pkg() { echo "$1 (Debian package $2; toolchains/install-deps.sh installs it)"; }

# --- what the host must provide --------------------------------------------------------------
# HIL_QEMU / HIL_KERNEL_VERSION override the lookups (the harness's own test uses them to check
# that a missing qemu or kernel fails with this message).
qemu="$(command -v "${HIL_QEMU:-qemu-system-x86_64}" || true)"
[[ -n "$qemu" ]] || fail "${HIL_QEMU:-qemu-system-x86_64} not found: install $(need_pkg qemu-system-x86_64 qemu-system-x86)"
busybox="$(command -v busybox || echo /bin/busybox)"
[[ -x "$busybox" ]] && ! ldd "$busybox" >/dev/null 2>&1 ||
  fail "no static busybox ($busybox): install $(need_pkg busybox busybox-static)"
for tool in ip candump cansend cangen cpio; do
  command -v "$tool" >/dev/null || fail "'$tool' not found: install $(need_pkg "$tool" "iproute2 / can-utils / cpio")"
done

# The kernel: the version linux-image-amd64 depends on, else the newest one with CAN modules.
kver="${HIL_KERNEL_VERSION:-}"
if [[ -z "$kver" ]]; then
  dep="$(dpkg-query -W -f='${Depends}' linux-image-amd64 2>/dev/null || true)"
  kver="$(sed -n 's/^linux-image-\([^ ,|]*\).*/\1/p' <<<"$dep")"
fi
if [[ -n "${HIL_KERNEL_VERSION:-}" && ! -d "/lib/modules/$kver/kernel/net/can" ]]; then
  fail "HIL_KERNEL_VERSION=$kver: no CAN modules in /lib/modules/$kver: install $(need_pkg "that kernel" linux-image-amd64)"
fi
if [[ -z "$kver" || ! -d "/lib/modules/$kver/kernel/net/can" ]]; then
  kver=""
  for d in $(ls -d /lib/modules/*/kernel/net/can 2>/dev/null | sort -V); do
    kver="$(basename "$(dirname "$(dirname "$(dirname "$d")")")")"
  done
fi
[[ -n "$kver" ]] || fail "no kernel with CAN modules in /lib/modules: install $(need_pkg linux-image-amd64 linux-image-amd64)"
vmlinuz="/boot/vmlinuz-$kver"
[[ -r "$vmlinuz" ]] || fail "kernel image $vmlinuz missing or unreadable: install $(need_pkg linux-image-amd64 linux-image-amd64)"
moddir="/lib/modules/$kver"

# Our scenario's programs.
# shellcheck source=/dev/null
HIL_PROGRAMS=""; HIL_INCLUDE=""; HIL_MODULES=""; HIL_TOOLS=""; source "$scenario"
declare -F hil_inside >/dev/null || fail "$scenario defines no hil_inside()"
for p in $HIL_PROGRAMS; do
  [[ -n "${programs[$p]:-}" && -x "${programs[$p]}" ]] || fail "program '$p' wanted by $scenario was not given or not built"
done
for t in $HIL_TOOLS; do
  PATH="$PATH:/usr/sbin:/sbin" command -v "${t%%:*}" >/dev/null ||
    fail "'${t%%:*}' not found: install $(need_pkg "${t%%:*}" "${t#*:}")"
done

# --- the initramfs ---------------------------------------------------------------------------
rm -rf "$work"; mkdir -p "$work/root"/{bin,sbin,lib/modules,proc,sys,dev,results,tmp} "$work/results"
root="$work/root"
ms() { echo $(( $(date +%s%N) / 1000000 )); }
secs() { printf "%d.%d" $(( $1 / 1000 )) $(( $1 % 1000 / 100 )); }
t0=$(ms)

copy_with_libs() {  # copy an executable to $root/bin and the shared libraries ldd lists for it
  local exe="$1"
  cp -L "$exe" "$root/bin/"
  ldd "$exe" 2>/dev/null | grep -o '/[^ ]*' | while read -r lib; do
    [[ -e "$root$lib" ]] && continue
    mkdir -p "$root$(dirname "$lib")"; cp -L "$lib" "$root$lib"
  done
}
cp "$busybox" "$root/bin/busybox"
for tool in ip candump cansend cangen; do copy_with_libs "$(command -v "$tool")"; done
for t in $HIL_TOOLS; do copy_with_libs "$(PATH="$PATH:/usr/sbin:/sbin" command -v "${t%%:*}")"; done
for p in $HIL_PROGRAMS; do copy_with_libs "${programs[$p]}"; done

# Modules and their dependencies from modules.dep, dependencies first; .ko.xz / .ko.zst unpacked
# (busybox insmod loads plain .ko).
declare -A loaded=()
modorder=()
resolve() {  # $1: path relative to $moddir
  local rel="$1" line dep
  [[ -n "${loaded[$rel]:-}" ]] && return 0
  loaded[$rel]=1
  line="$(grep -m1 "^$rel:" "$moddir/modules.dep" || true)"
  for dep in ${line#*:}; do resolve "$dep"; done
  modorder+=("$rel")
}
for m in can-raw vcan virtio_blk virtio_pci $HIL_MODULES; do
  rel="$(grep -m1 -E "(^|/)${m//_/[-_]}\.ko(\.xz|\.zst|\.gz)?:" "$moddir/modules.dep" | cut -d: -f1 || true)"
  if [[ -z "$rel" ]]; then
    grep -q -E "/${m//_/[-_]}\.ko" "$moddir/modules.builtin" 2>/dev/null && continue  # built in
    fail "kernel module $m not found for kernel $kver in $moddir"
  fi
  resolve "$rel"
done
: >"$root/modules.order"
for rel in "${modorder[@]}"; do
  base="$(basename "$rel")"; out="$root/lib/modules/${base%%.ko*}.ko"
  case "$rel" in
    *.ko.xz) xz -dc "$moddir/$rel" >"$out" ;;
    *.ko.zst) zstd -qdc "$moddir/$rel" >"$out" ;;
    *.ko.gz) gzip -dc "$moddir/$rel" >"$out" ;;
    *) cp "$moddir/$rel" "$out" ;;
  esac
  echo "/lib/modules/$(basename "$out")" >>"$root/modules.order"
done

# HIL_INCLUDE: helper files beside the scenario that it shares with others, put before it.
for f in $HIL_INCLUDE; do
  [[ -r "$(dirname "$scenario")/$f" ]] || fail "HIL_INCLUDE file '$f' of $scenario not found"
done
{ for f in $HIL_INCLUDE; do cat "$(dirname "$scenario")/$f"; done; cat "$scenario"; } >"$root/scenario.sh"
cat >"$root/init" <<'INIT'
#!/bin/busybox sh
/bin/busybox --install -s /bin
export PATH=/bin:/sbin
mount -t proc proc /proc; mount -t sysfs sys /sys; mount -t devtmpfs dev /dev
for m in $(cat /modules.order); do insmod "$m" || echo "HIL-INIT: insmod $m failed"; done
ip link set lo up
ip link add dev vcan0 type vcan && ip link set up vcan0 || echo "FAIL vcan0 could not be created"
HIL_PIDS=""
# Starts `candump -L IFACE` into /results/NAME.candump (NAME defaults to the scenario's name).
hil_candump() { candump -L "$1" >"/results/${2:-$HIL_NAME}.candump" & HIL_PIDS="$HIL_PIDS $!"; sleep 0.2; }
# A burst of random frames on IFACE (2000 standard, 300 extended, 200 RTR) between two 7FF marker
# frames ("HILGBEG1" / "HILGEND1"): hil-check-candump --window-id 7FF excuses what lies between.
hil_garbage_burst() {
  cansend "$1" 7FF#48494C4742454731
  cangen "$1" -g 0 -n 2000 -I r -L r -D r
  cangen "$1" -g 0 -n 300 -e -I r -L r -D r
  cangen "$1" -g 0 -n 200 -R -I r
  cansend "$1" 7FF#48494C47454E4431
}
# Stops everything hil_candump started (and anything the scenario added to HIL_PIDS).
hil_stop() { sleep 0.2; for p in $HIL_PIDS; do kill "$p" 2>/dev/null; done; wait; }
HIL_NAME="$(sed -n 's/.*hil.name=\([^ ]*\).*/\1/p' /proc/cmdline)"
. /scenario.sh
cd /results
echo "HIL-START $HIL_NAME"
hil_inside >/results/inside.log 2>&1
rc=$?
cat /results/inside.log
hil_stop >/dev/null 2>&1
echo "HIL-INSIDE-RC $rc"
cd /
tar -cf /dev/vda -C /results . && sync && echo "HIL-RESULTS-WRITTEN"
echo "HIL-END"
poweroff -f
INIT
chmod +x "$root/init"
(cd "$root" && find . | cpio -o -H newc --quiet) >"$work/initrd.cpio"
truncate -s 64M "$work/results.img"
t1=$(ms)

# --- boot ------------------------------------------------------------------------------------
# Timing checks need the VM to get a host core: show how busy the host was.
load_before="$(cut -d' ' -f1 /proc/loadavg)"
echo "HIL $name: kernel $kver, initramfs $(du -h "$work/initrd.cpio" | cut -f1) built in $(secs $((t1 - t0))) s"
# no_timer_check: on a loaded host the emulated timer can miss the kernel's IO-APIC timer check,
# which then panics ("IO-APIC + timer doesn't work!"); seen under TCG at load 14 on 2 cores.
set +e
timeout --foreground "$timeout_s" "$qemu" -accel tcg -m "${HIL_MEM_MB:-512}" -smp "${HIL_SMP:-1}" -nographic -no-reboot -nodefaults \
  -serial stdio -kernel "$vmlinuz" -initrd "$work/initrd.cpio" \
  -drive "file=$work/results.img,format=raw,if=virtio" \
  -append "console=ttyS0 quiet panic=-1 no_timer_check rdinit=/init hil.name=$name" </dev/null >"$work/console.log" 2>&1
qrc=$?
set -e
t2=$(ms)
# The console without carriage returns and the terminal resets SeaBIOS prints.
tr -d '\r' <"$work/console.log" | sed 's/\x1bc//g; s/\x1b\[[0-9;?]*[a-zA-Z]//g' >"$work/console.txt"
sed -n '/^HIL-START/,/^HIL-END/p' "$work/console.txt"
echo "HIL $name: VM ran $(secs $((t2 - t1))) s (qemu exit $qrc); host load average $load_before -> $(cut -d' ' -f1 /proc/loadavg) on $(nproc) cores"
[[ $qrc -ne 124 ]] || fail "VM timed out after $timeout_s s (console: $work/console.log)"
grep -q '^HIL-END' "$work/console.txt" || fail "VM did not run the scenario to its end (console: $work/console.log)"
grep -q '^HIL-RESULTS-WRITTEN' "$work/console.txt" || fail "VM could not write its results disk"
tar -xf "$work/results.img" -C "$work/results"
for f in "$work/results"/*.candump; do [[ -e "$f" ]] && mkdir -p "$logs" && cp "$f" "$logs/"; done

inside_rc="$(sed -n 's/^HIL-INSIDE-RC \([0-9]*\).*/\1/p' "$work/console.txt")"
[[ "$inside_rc" == "0" ]] || fail "hil_inside returned ${inside_rc:-?}"
! grep -q '^FAIL' "$work/results/inside.log" || fail "inside the VM: $(grep '^FAIL' "$work/results/inside.log" | head -5 | tr '\n' ';')"
if declare -F hil_check >/dev/null; then
  for p in "${programs[@]}"; do PATH="$(dirname "$p"):$PATH"; done
  (cd "$work/results" && hil_check) || fail "hil_check failed"
fi
echo "HIL $name: PASS"
