# The left inner camera sends nothing (cable, driver): health 'no frame' after max_age_s.
description: left inner camera silent
faults: [{at: 4.0, type: camera_silent, camera: kinect_inner_left}]
