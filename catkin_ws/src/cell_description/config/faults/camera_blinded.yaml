# Half of the left inner camera's pixels become invalid (occlusion, bad lighting), above n_th = 0.3.
description: left inner camera 50 % invalid
faults: [{at: 4.0, type: camera_blinded, camera: kinect_inner_left, fraction: 0.5}]
