# The default scenario of `./cell run`: the robot polishes the part with the spindle, an operator
# comes in through the left sliding door, works next to the table, leaves; a passer-by walks past
# the right door outside. Keys: README.md, "Scenario files".
name: default
description: robot polishing, operator entering and leaving, passer-by outside
duration_s: 120
seed: 1
robot:
  tool: spindle
  loop: true
  program:
    - {axes: [-0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0]}
    - {axes: [0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0], speed_mm_s: 100}
    - {axes: [0.3, 1.25, 0.30, -0.20, 0.0, 1.45, 0.0], speed_mm_s: 250}
    - {axes: [-0.3, 1.85, 0.30, -0.20, 0.0, 1.45, 0.0], speed_mm_s: 250}
cell:
  doors: {sliding_door_left: open, sliding_door_right: closed, hinged_door_left: closed, hinged_door_right: closed}
people:
  - name: operator
    sex: male
    percentile: 50
    start: {xy: [-4.0, 0.6], heading_deg: 0}
    actions:
      - {at: 5, walk: {to: [[-2.0, 0.6], [-1.1, 0.3]], speed_mps: 1.2}}
      - {at: 12, stand: {heading_deg: 0}}
      - {at: 14, reach: {target: [-0.7, 0.4, 1.0], hand: right, duration_s: 6}}
      - {at: 30, walk: {to: [[-2.0, 0.6], [-4.0, 0.6]], speed_mps: 1.2}}
      - {at: 60, walk: {to: [[-2.0, 0.6], [-1.2, 0.0]], speed_mps: 1.0}}
      - {at: 80, walk: {to: [[-2.0, 0.6], [-4.0, 0.6]], speed_mps: 1.4}}
  - name: passer_by
    sex: female
    percentile: 30
    start: {xy: [4.5, -2.5], heading_deg: 90}
    actions:
      - {at: 3, walk: {to: [[4.5, 3.5]], speed_mps: 1.3}}
      - {at: 50, walk: {to: [[4.5, -2.5]], speed_mps: 1.3}}
