camera:
  calibration: cal.yaml
  size: [640, 480]
robot:
  width_m: 0.5
  - a
  - b: {x: 1, y: [2, 3]}
