# Jetson Orin Nano developer kit (P3767 module on the P3768 carrier). Schema: board/sim/board.yaml,
# app/run/config.cpp (parse_board). CUDA arch: sm_87 (not a schema key yet: cuda/ builds for it).
# GPIO lines are offsets inside the chip labelled tegra234-gpio (libgpiod opens chips by label), from
# NVIDIA's Jetson.GPIO pin table (lib/python/Jetson/GPIO/gpio_pin_data.py, JETSON_ORIN_NX_PIN_DEFS,
# which serves the Orin Nano devkit too): 40-pin header pin 29 = GPIO01 = PQ.05 = line 105,
# pin 31 = GPIO11 = PQ.06 = line 106. Checked against that table only, not on hardware; JetPack 6
# needs the pins set to GPIO in the pinmux (jetson-io) before they read or drive.
# CAN: one controller (mttcan, can0) on the carrier's 4-pin CAN header (J17), not on the 40-pin header.
name: jetson-orin-nano
description: Jetson Orin Nano devkit, USB stereo camera, two ODrives on can0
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
  estop_line: 105
  estop_active_low: true
  led_chip: tegra234-gpio
  led_line: 106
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
