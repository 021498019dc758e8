# Unplug and replug of the USB camera under `stereonav grab`: stereonav-uvc-usbip drops the
# connection after 10 frames (vhci-hcd reports the device gone) and takes it back 1.5 s later, a
# watcher re-attaches it; grab must report the disconnect, reconnect when the device returns
# (libusb learns of it from udev) and count both, every grab accounted for, no crash and no hang
# (libusb 1.0.26 / libuvc 0.0.6 abort or hang when an unplugged handle is closed; hal/uvc's
# workaround keeps such handles, docs/camera-uvc.md).
HIL_PROGRAMS="stereonav stereonav-uvc-usbip"
HIL_INCLUDE="lib/uvc_camera.sh"
HIL_MODULES="vhci-hcd"
HIL_TOOLS="usbip:usbip udevadm:udev"
HIL_MEM_MB=1024

hil_inside() {
  uvc_start --width 320 --height 120 --fps 10 --unplug-after 10 --unplug-ms 1500 || return 1
  # The replug: re-attach whenever the camera is gone.
  ( while true; do [ -e /sys/bus/usb/devices/1-1 ] || uvc_attach >/dev/null; sleep 0.5; done ) &
  HIL_PIDS="$HIL_PIDS $!"
  timeout 90 stereonav grab --camera "uvc:1d6b:0104?width=320&height=120&fps=10" --frames 60 --timeout-ms 300 \
    --json >/results/unplug.json 2>/results/unplug.err
  echo "grab rc $?"
  echo "grab unplug: $(cat /results/unplug.json)"
  cat /results/unplug.err /results/camera.log
}

json_num() { sed -n "s/.*\"$2\":\([0-9.]*\).*/\1/p" "$1"; }
hil_check() {
  grep -q '^grab rc 0' inside.log || { echo "FAIL grab did not exit 0 (crash or hang)"; return 1; }
  local ok inc to dis d r
  ok=$(json_num unplug.json frames_ok); inc=$(json_num unplug.json frames_incomplete)
  to=$(json_num unplug.json frames_timeout); dis=$(json_num unplug.json frames_disconnected)
  d=$(json_num unplug.json disconnects); r=$(json_num unplug.json reconnects)
  echo "uvc_unplug: frames_ok $ok, incomplete $inc, timeouts $to, disconnected $dis, disconnects $d, reconnects $r"
  [ $((ok + inc + to + dis)) -eq 60 ] || { echo "FAIL: grabs do not add up to 60"; return 1; }
  [ "$d" -ge 1 ] && [ "$r" -ge 1 ] || { echo "FAIL: no disconnect and reconnect counted"; return 1; }
  [ "$ok" -ge 30 ] || { echo "FAIL: only $ok frames"; return 1; }
  grep -q 'uvc-usbip: unplugged after 10 frames' camera.log || { echo "FAIL: the camera never unplugged"; return 1; }
}
