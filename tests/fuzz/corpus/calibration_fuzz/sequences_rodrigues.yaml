%YAML:1.0
---
image_width: 640
image_height: 480
K1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: f
   data: [ 350., 0., 320., 0., 350., 240., 0., 0., 1. ]
D1: [ -0.1, 0.01, 0.001, -0.002, 0.0003, 0., 0., 0. ]
K2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 351., 0., 318., 0., 351., 241., 0., 0., 1. ]
D2: [ -0.09, 0.02, 0., 0. ]
R: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0., 0.01, 0. ]
T: [ -0.12, 0.001, 0.002 ]
