# Helpers for the uvc_* scenarios: the USB/IP camera (stereonav-uvc-usbip) attached through
# vhci-hcd, udevd for libusb's hotplug, and checks of the grab JSON.
# Starts udevd (libusb learns of a replugged camera from its events) and the camera with ARGS;
# attaches it and waits until the device is on vhci-hcd's bus.
uvc_start() {
  mkdir -p /run/udev /etc/udev
  ln -sf /bin/udevadm /bin/systemd-udevd
  systemd-udevd --daemon >/dev/null 2>&1
  stereonav-uvc-usbip "$@" >>/results/camera.log 2>&1 &
  HIL_PIDS="$HIL_PIDS $!"
  sleep 0.5
  uvc_attach
}
# One attach (the camera serves one connection at a time: a second import would wait behind the
# first), then up to 10 s for the kernel to enumerate it.
uvc_attach() {
  usbip attach -r 127.0.0.1 -b 1-1 >/dev/null 2>&1
  for i in $(seq 1 40); do
    [ -e /sys/bus/usb/devices/1-1/idVendor ] && { echo "uvc: attached $(cat /sys/bus/usb/devices/1-1/idVendor):$(cat /sys/bus/usb/devices/1-1/idProduct) at $(cat /sys/bus/usb/devices/1-1/speed) Mb/s"; return 0; }
    sleep 0.25
  done
  echo "FAIL uvc: the camera did not attach"
  return 1
}
# Detaches the camera and stops every camera process.
uvc_stop() {
  usbip detach -p 0 >/dev/null 2>&1
  killall stereonav-uvc-usbip 2>/dev/null
  sleep 0.5
}
