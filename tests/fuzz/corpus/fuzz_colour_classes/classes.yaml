classes:
  - name: red_patch
    y: [78, 96]
    u: [99, 138]
    v: [120, 230]
    display: [190, 39, 39]
  - name: blue_box
    y: [20, 90]
    u: [140, 200]
    v: [60, 120]
