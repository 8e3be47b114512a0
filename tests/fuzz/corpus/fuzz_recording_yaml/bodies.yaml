bodies:
  - name: head
    markers:
      - {label: head_1, position: [0.27, 0.04, 0.02]}
      - {label: head_2, position: [-0.14, 0.25, 0.05]}
      - {label: head_3, position: [-0.17, -0.21, 0.09]}
    sensor: head_camera
    T_body_sensor: {translation: [0.06, -0.03, 0.09], rotation: [0.5, -0.5, 0.5, -0.5]}
  - name: goal
    markers:
      - {label: goal_1, position: [0.1, 0, 0]}
      - {label: goal_2, position: [0, 0.1, 0]}
      - {label: goal_3, position: [-0.1, -0.1, 0]}
