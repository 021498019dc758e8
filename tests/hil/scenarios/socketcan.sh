# SocketCanBus on a real vcan0: send/receive, empty receive, error frames, link down/up,
# interface removed and re-created, a burst of random frames (tests/hil/socketcan_hil_test.cpp).
HIL_PROGRAMS="socketcan_hil_test"

hil_inside() {
  hil_candump vcan0
  socketcan_hil_test vcan0
}

hil_check() {
  grep -q '^PASS socketcan_hil_test' inside.log
}
