# Half of the left inner camera's pixels become invalid (occlusion, bad lighting): with the 28.6 %
# an empty cell shows anyway, 64 %, above n_th = 0.4.
description: left inner camera 50 % invalid
faults: [{at: 4.0, type: camera_blinded, camera: kinect_inner_left, fraction: 0.5}]
