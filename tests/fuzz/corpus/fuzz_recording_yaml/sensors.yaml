sensors:
  - {name: head_camera, kind: camera, calibration: head_camera.yaml, body: head}
  - {name: tof, kind: tof, calibration: tof.yaml, body: head}
  - {name: overhead, kind: camera, calibration: overhead.yaml}
