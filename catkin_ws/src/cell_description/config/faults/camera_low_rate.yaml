# The left inner camera drops to 10 Hz, below F_th = 20 Hz (paper section 6.3).
description: left inner camera at 10 Hz
faults: [{at: 4.0, type: camera_freeze, camera: kinect_inner_left, rate_hz: 10}]
