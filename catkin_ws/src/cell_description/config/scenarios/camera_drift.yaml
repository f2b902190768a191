# Section 6.3: a calibration fault. The left inner camera is knocked (5 cm, 2 degrees) at 3 s
# while nobody is in the cell: the virtual robot no longer covers the real one, the robot shows
# up as an obstacle beside itself, and the distance jumps from "nothing within rho" to a few
# centimetres: the discontinuity check flags it.
name: camera_drift
description: the left inner camera is knocked 5 cm and 2 degrees at 3 s
duration_s: 5
seed: 7
robot:
  tool: spindle
  loop: true
  program:
    - {axes: [-0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0]}
    - {axes: [0.3, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0], speed_mm_s: 100}
faults:
  - {at: 3.0, type: camera_drift, camera: kinect_inner_left, xyz: [0.05, 0.0, 0.0], rpy: [0.0, 0.0, 0.035]}
