# The left inner camera repeats its last image (a driver hang): health 'frozen' after max_repeats.
description: left inner camera frozen
faults: [{at: 4.0, type: camera_freeze, camera: kinect_inner_left}]
