# Laser scanners (section 4.2): three people of different stature come into the cabin through
# both sliding doors and a front door, walk close to the table and to the robot's base at both
# ends of the track, stand, and leave; the robot runs its program meanwhile.
name: scanner_people
description: three people walking in the cabin, near the table and the robot base, and leaving
duration_s: 40
seed: 42
robot:
  tool: spindle
  loop: true
  program:
    - {axes: [-1.2, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0]}
    - {axes: [1.2, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0], speed_mm_s: 250}
    - {axes: [1.2, 1.25, 0.30, -0.20, 0.0, 1.45, 0.0], speed_mm_s: 250}
    - {axes: [-1.2, 1.85, 0.30, -0.20, 0.0, 1.45, 0.0], speed_mm_s: 250}
cell:
  doors: {sliding_door_left: open, sliding_door_right: open, hinged_door_left: open, hinged_door_right: closed}
people:
  - name: tall
    sex: male
    percentile: 95
    start: {xy: [-4.0, 0.6], heading_deg: 0}
    actions:
      - {at: 1, walk: {to: [[-2.0, 0.6], [-2.1, -0.3]], speed_mps: 1.2}}
      - {at: 6, stand: {heading_deg: -90}}
      - {at: 9, walk: {to: [[-1.0, 0.05], [0.0, 0.0]], speed_mps: 0.8}}
      - {at: 14, stand: {heading_deg: 90}}
      - {at: 20, walk: {to: [[-2.0, 0.6], [-4.0, 0.6]], speed_mps: 1.2}}
  - name: small
    sex: female
    percentile: 5
    start: {xy: [-0.4, 3.0], heading_deg: -90}
    actions:
      - {at: 2, walk: {to: [[-0.4, 1.4], [0.9, 1.0], [0.9, 0.3]], speed_mps: 1.0}}
      - {at: 8, stand: {heading_deg: 180}}
      - {at: 12, walk: {to: [[0.9, 1.2], [-0.4, 1.4], [-0.4, 3.0]], speed_mps: 1.0}}
      - {at: 24, walk: {to: [[-0.4, 1.4], [-1.2, 1.3]], speed_mps: 1.3}}
      - {at: 32, walk: {to: [[-0.4, 1.4], [-0.4, 3.0]], speed_mps: 1.3}}
  - name: medium
    sex: male
    percentile: 50
    start: {xy: [4.0, 0.6], heading_deg: 180}
    actions:
      - {at: 4, walk: {to: [[2.0, 0.6], [2.0, -0.35]], speed_mps: 1.0}}
      - {at: 10, stand: {heading_deg: -90}}
      - {at: 16, walk: {to: [[1.5, 0.2], [2.0, 0.6], [4.0, 0.6]], speed_mps: 1.4}}
      - {at: 26, walk: {to: [[2.0, 0.6], [1.8, 1.2]], speed_mps: 1.0}}
      - {at: 34, walk: {to: [[2.0, 0.6], [4.0, 0.6]], speed_mps: 1.4}}
