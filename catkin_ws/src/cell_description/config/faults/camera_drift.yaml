# The left inner camera is knocked 5 cm and 2 degrees off its calibration: the robot no longer
# lines up with its rendering, the distance jumps (the discontinuity detector of section 6.3).
description: left inner camera knocked off its calibration
faults: [{at: 4.0, type: camera_drift, camera: kinect_inner_left, xyz: [0.05, 0.0, 0.0], rpy: [0.0, 0.0, 0.035]}]
