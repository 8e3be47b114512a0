classes: [{name: a, y: [0, 255], u: [0, 255], v: [0, 255], display: [0, 0, 0]}]
