# Laser scanners (section 4.2): nobody in the cell for 10 minutes while the robot and its track
# carriage run their whole program, down to the scan plane; no person may be reported.
name: scanner_empty_cell
description: the robot and the carriage running their program in the empty cell, doors closed
duration_s: 600
seed: 7
robot:
  tool: spindle
  loop: true
  program:
    - {axes: [-1.4, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0]}
    - {axes: [1.4, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0], speed_mm_s: 250}
    - {axes: [1.4, 0.0, 1.0, -0.10, 0.0, 1.20, 0.0], speed_mm_s: 250}
    - {axes: [0.0, -1.5708, 1.1, -0.20, 0.0, 1.00, 0.0], speed_mm_s: 250}
    - {axes: [-1.4, 3.0, 1.0, -0.10, 0.0, 1.20, 0.0], speed_mm_s: 250}
    - {axes: [-1.4, 1.25, 0.30, -0.20, 0.0, 1.45, 0.0], speed_mm_s: 250}
cell:
  doors: {sliding_door_left: closed, sliding_door_right: closed, hinged_door_left: closed, hinged_door_right: closed}
people: []
