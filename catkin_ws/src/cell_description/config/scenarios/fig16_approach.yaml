# Paper fig. 16: a person approaches the moving robot inside the cell for about 8 s; both inner
# cameras see the approach (d_1(t), d_2(t)). The operator comes in through the front doors and
# works at the table in front of the robot, beside (not between) the inner cameras' lines of sight.
name: fig16_approach
description: a person walks in through the front doors to the table and reaches towards the tool
duration_s: 10
seed: 16
robot:
  tool: spindle
  loop: true
  program:
    - {axes: [-0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0]}
    - {axes: [0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0], speed_mm_s: 50}
cell:
  doors: {hinged_door_left: open, hinged_door_right: open}
people:
  - name: operator
    sex: male
    percentile: 50
    start: {xy: [-0.3, 2.6], heading_deg: -90}
    actions:
      - {at: 0.5, walk: {to: [[-0.3, 1.3]], speed_mps: 0.5}}
      - {at: 4.0, reach: {target: [-0.3, 0.6, 1.08], hand: right, duration_s: 4}}
      - {at: 8.0, walk: {to: [[-0.3, 2.6]], speed_mps: 1.0}}
