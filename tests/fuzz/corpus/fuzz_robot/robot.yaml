name: small_biped
foot: {length: 0.16, width: 0.09}
stance_width: 0.1
step_over_height: 0.02
max_step_up: 0.015
max_step_down: 0.015
max_foothold_spread: 0.005
step_cycle_s: 0.6
steps:
  - [0.0, -0.1, 0]
  - [0.04, -0.1, 0]
  - [0.02, -0.12, 10]
  - [-0.02, -0.1, -10]
chain: {hip_width: 0.1, thigh: 0.1, shin: 0.1, ankle_height: 0.045, pelvis_height: 0.33,
        head_height: 0.5}
