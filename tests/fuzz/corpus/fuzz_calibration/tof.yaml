%YAML:1.0
---
image_width: 176
image_height: 144
flags: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 148.2, 0., 88.1, 0., 148.9, 71.6, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 4
   dt: d
   data: [ -0.8, 0.6, 0., 0. ]
avg_reprojection_error: 0.3
offset_mask: tof_offsets.tiff
offset_valid_interval: !!opencv-matrix
   rows: 2
   cols: 1
   dt: d
   data: [ 0.5, 4.5 ]
depth_scale: 1000.
