foot:
  length: 0.24
  width: 0.14
stance_width: 0.19
step_over_height: 0.15
max_step_up: 0.15
max_step_down: 0.15
max_foothold_spread: 0.01
step_cycle_s: 0.8
steps: [[0.2, -0.19, 0], [0.1, -0.24, -15]]
