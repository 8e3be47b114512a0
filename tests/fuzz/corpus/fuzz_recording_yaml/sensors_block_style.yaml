sensors:
  - name: depth
    kind: depth
    calibration: depth.yaml
    body: head
