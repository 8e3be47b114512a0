%YAML:1.0
image_width: 320
image_height: 240
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: f
   data: [ 300, 0, 160, 0, 300, 120, 0, 0, 1 ]
distortion_coefficients: !!opencv-matrix
   rows: 8
   cols: 1
   dt: d
   data: [ 0.1, -0.2, 0.001, 0.002, 0.05, 0.01, 0.02, 0.003 ]
