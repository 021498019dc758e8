# The unmodified `stereonav grab` against a USB stereo camera on a real USB stack: libuvc and
# libusb in the VM, usbfs, vhci-hcd, USB/IP over loopback to stereonav-uvc-usbip (a UVC 1.0 device
# in user space: descriptors, probe/commit, a bulk streaming endpoint; docs/hil.md). YUYV 320x120
# side by side, then MJPEG 640x240 (4:2:2 JPEGs, decoded by uvc:'s libjpeg-turbo): every grab
# accounted for, the frames saved and checked pixel for pixel against the camera's pattern (MJPEG:
# 99 % within 12 levels), no heap allocation in grab() after the first.
HIL_PROGRAMS="stereonav stereonav-uvc-usbip"
HIL_INCLUDE="lib/uvc_camera.sh"
HIL_MODULES="vhci-hcd"
HIL_TOOLS="usbip:usbip udevadm:udev"
HIL_MEM_MB=1024

hil_inside() {
  uvc_start --width 320 --height 120 --fps 10 || return 1
  mkdir -p /results/yuyv /results/mjpeg
  stereonav grab --camera "uvc:1d6b:0104?width=320&height=120&fps=10" --frames 20 --timeout-ms 2000 \
    --save /results/yuyv --json >/results/yuyv.json 2>/results/yuyv.err
  echo "grab yuyv: $(cat /results/yuyv.json)"
  uvc_stop
  uvc_start --width 640 --height 240 --fps 10 --format mjpeg || return 1
  stereonav grab --camera "uvc:1d6b:0104?width=640&height=240&fps=10&format=mjpeg" --frames 20 --timeout-ms 2000 \
    --save /results/mjpeg --json >/results/mjpeg.json 2>/results/mjpeg.err
  echo "grab mjpeg: $(cat /results/mjpeg.json)"
  uvc_stop
  cat /results/camera.log
}

# One grab JSON: the field's number.
json_num() { sed -n "s/.*\"$2\":\([0-9.]*\).*/\1/p" "$1"; }
check_grab() {  # FILE N WIRE
  local ok inc to dis
  ok=$(json_num "$1" frames_ok); inc=$(json_num "$1" frames_incomplete)
  to=$(json_num "$1" frames_timeout); dis=$(json_num "$1" frames_disconnected)
  [ -n "$ok" ] || { echo "FAIL $1: no grab JSON"; return 1; }
  [ $((ok + inc + to + dis)) -eq "$2" ] || { echo "FAIL $1: $ok+$inc+$to+$dis grabs, not $2"; return 1; }
  [ "$ok" -ge $(($2 * 3 / 4)) ] || { echo "FAIL $1: only $ok of $2 frames"; return 1; }
  grep -q "\"wire_format\":\"$3\"" "$1" || { echo "FAIL $1: wire format not $3"; return 1; }
  grep -q '"heap_allocations":0' "$1" || { echo "FAIL $1: grab() allocated"; return 1; }
}

hil_check() {
  check_grab yuyv.json 20 yuyv &&
    stereonav-uvc-usbip --check yuyv --width 320 --height 120 &&
    check_grab mjpeg.json 20 mjpeg &&
    stereonav-uvc-usbip --check mjpeg --width 640 --height 240 --tolerance 12
}
