# Jetson AGX Orin developer kit (P3701 module on the P3737 carrier). Schema: board/sim/board.yaml,
# app/run/config.cpp (parse_board). CUDA arch: sm_87 (not a schema key yet: cuda/ builds for it).
# GPIO lines are offsets inside the chip labelled tegra234-gpio (libgpiod opens chips by label), from
# NVIDIA's Jetson.GPIO pin table (lib/python/Jetson/GPIO/gpio_pin_data.py, JETSON_ORIN_PIN_DEFS):
# 40-pin header pin 7 = MCLK05 = PQ.06 = line 106, pin 22 = GPIO17 = PP.04 = line 96. Checked against
# that table only, not on hardware; the pins must be GPIO in the pinmux (jetson-io).
# CAN: two controllers (mttcan) on the 40-pin header: can0 on pins 29/31 (CAN0_DIN/DOUT), can1 on
# pins 37/33 (CAN1_DIN/DOUT); a transceiver is needed on the robot side. The motors use can0.
name: jetson-agx-orin
description: Jetson AGX Orin devkit, USB stereo camera, two ODrives on can0 (can1 free)
camera:
  uri: "uvc:2b03:f582?width=2560&height=720&fps=30"
  height_m: 0.5
  pitch_deg: 15
  roll_deg: 0
  yaw_deg: 0
  x_m: 0.1
  y_m: 0
can:
  interface: can0
  protocol: odrive
  node_ids: [0, 1]
  # The ODrives' own watchdog, armed and read back at every start (docs/can.md): endpoint ids of
  # firmware 0.6.10; check them against the flat_endpoints.json of the firmware you flash.
  watchdog: on
  watchdog_timeout_ms: 300
  odrive_watchdog_timeout_endpoint: 200
  odrive_enable_watchdog_endpoint: 201
gpio:
  estop_chip: tegra234-gpio
  estop_line: 106
  estop_active_low: true
  led_chip: tegra234-gpio
  led_line: 96
robot:
  radius_m: 0.25
  height_m: 0.6
  track_m: 0.40
  wheel_radius_m: 0.08
  gear_ratio: 1
  wheel_direction: [1, 1]
limits:
  v_max_mps: 0.5
  omega_max_radps: 1.0
  acc_lin_mps2: 0.5
  acc_ang_radps2: 1.5
