# Issue 18 item 6: people of the 5th to 95th percentile walk in at 1.6 m/s (ISO 13855's walking
# speed) through each of the four doors while the robot works at 100 mm/s, towards the robot
# across the inner cameras' views of it, stop, and walk out again at the same speed. Each door sees
# a tall man (95th percentile) and a small woman (5th), one after the other. Their bodies hide the
# robot from a camera at once (the occlusion rule makes that camera's distance drop to near 0 and
# rise again when they are past): no camera fault may come of it, neither the discontinuity check
# nor the calibration check (test/walkers_no_camera_fault.test).
name: walkers_all_doors
description: eight people of the 5th-95th percentile walk in at 1.6 m/s through the four doors and out again
duration_s: 15
seed: 18
robot:
  tool: spindle
  loop: true
  program:
    - {axes: [-0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0]}
    - {axes: [0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0], speed_mm_s: 100}
cell:
  doors: {sliding_door_left: open, sliding_door_right: open, hinged_door_left: open, hinged_door_right: open}
people:
  - name: tall_left_side
    sex: male
    percentile: 95
    start: {xy: [-3.6, 0.6], heading_deg: 0}
    actions:
      - {at: 0.5, walk: {to: [[-1.1, 0.45]], speed_mps: 1.6}}
      - {at: 2.6, walk: {to: [[-3.6, 0.6]], speed_mps: 1.6}}
      - {at: 4.4, leave: {}}
  - name: small_left_front
    sex: female
    percentile: 5
    start: {xy: [-1.5, 2.8], heading_deg: -90}
    actions:
      - {at: 2.0, walk: {to: [[-1.5, 1.6], [-0.9, 0.75]], speed_mps: 1.6}}
      - {at: 4.0, walk: {to: [[-1.5, 1.6], [-1.5, 2.8]], speed_mps: 1.6}}
      - {at: 5.8, leave: {}}
  - name: tall_right_front
    sex: male
    percentile: 95
    start: {xy: [1.5, 2.8], heading_deg: -90}
    actions:
      - {at: 3.5, walk: {to: [[1.5, 1.6], [0.9, 0.75]], speed_mps: 1.6}}
      - {at: 5.5, walk: {to: [[1.5, 1.6], [1.5, 2.8]], speed_mps: 1.6}}
      - {at: 7.3, leave: {}}
  - name: small_right_side
    sex: female
    percentile: 5
    start: {xy: [3.6, 0.6], heading_deg: 180}
    actions:
      - {at: 5.0, walk: {to: [[1.1, 0.45]], speed_mps: 1.6}}
      - {at: 7.1, walk: {to: [[3.6, 0.6]], speed_mps: 1.6}}
      - {at: 8.9, leave: {}}
  - name: small_left_side
    sex: female
    percentile: 5
    start: {xy: [-3.6, 0.6], heading_deg: 0}
    actions:
      - {at: 6.5, walk: {to: [[-1.1, 0.45]], speed_mps: 1.6}}
      - {at: 8.6, walk: {to: [[-3.6, 0.6]], speed_mps: 1.6}}
      - {at: 10.4, leave: {}}
  - name: tall_left_front
    sex: male
    percentile: 95
    start: {xy: [-1.5, 2.8], heading_deg: -90}
    actions:
      - {at: 8.0, walk: {to: [[-1.5, 1.6], [-0.9, 0.75]], speed_mps: 1.6}}
      - {at: 10.0, walk: {to: [[-1.5, 1.6], [-1.5, 2.8]], speed_mps: 1.6}}
      - {at: 11.8, leave: {}}
  - name: small_right_front
    sex: female
    percentile: 5
    start: {xy: [1.5, 2.8], heading_deg: -90}
    actions:
      - {at: 9.5, walk: {to: [[1.5, 1.6], [0.9, 0.75]], speed_mps: 1.6}}
      - {at: 11.5, walk: {to: [[1.5, 1.6], [1.5, 2.8]], speed_mps: 1.6}}
      - {at: 13.3, leave: {}}
  - name: tall_right_side
    sex: male
    percentile: 95
    start: {xy: [3.6, 0.6], heading_deg: 180}
    actions:
      - {at: 11.0, walk: {to: [[1.1, 0.45]], speed_mps: 1.6}}
      - {at: 13.1, walk: {to: [[3.6, 0.6]], speed_mps: 1.6}}
      - {at: 14.9, leave: {}}
