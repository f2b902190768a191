# A person comes in through the left sliding door and walks along the left inner camera's line
# of sight to the robot: that camera sees the person in front of the robot, and the occlusion
# rule (fig. 14) makes its distance conservative (near 0) while the person occludes the robot.
name: side_door_approach
description: a person walks from the left door to the robot, between the left inner camera and the robot
duration_s: 10
seed: 16
robot:
  tool: spindle
  loop: true
  program:
    - {axes: [-0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0]}
    - {axes: [0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0], speed_mm_s: 50}
cell:
  doors: {sliding_door_left: open}
people:
  - name: operator
    sex: male
    percentile: 50
    start: {xy: [-2.2, 0.6], heading_deg: 0}
    actions:
      - {at: 0.5, walk: {to: [[-1.0, 0.45]], speed_mps: 0.5}}
      - {at: 4.0, reach: {target: [-0.35, 0.5, 1.05], hand: right, duration_s: 4}}
      - {at: 8.0, walk: {to: [[-2.2, 0.6]], speed_mps: 1.0}}
