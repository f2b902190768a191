# Sensor calibration of the cell: the one place where camera intrinsics, camera extrinsics and
# scanner poses live. The URDF generator (urdf/generate_cell.py) writes these poses into
# urdf/cell.urdf, and the launch files load this file under the parameter namespace /cell_sensors.
# A test (cell_description/test_cell_description) fails when the URDF and this file disagree:
# after editing a pose here, run `./cell generate`.
#
# Frames (REP 103/105): `cell` is the world frame, origin on the floor at the cabin centre,
# x along the track, y towards the operator side (front), z up. Each camera pose is the pose of
# `<camera>_link` in `cell` (REP 103 body frame: x forward along the optical axis, z up);
# `<camera>_depth_optical_frame` is fixed to it with rpy (-pi/2, 0, -pi/2) (z forward, x right,
# y down). Each scanner pose is the pose of `<scanner>_link` in `cell`; its scan plane is that
# frame's x-y plane and angle 0 is its x axis (REP 117 LaserScan).
# Units: metres, radians, pixels, hertz.

cameras:
  # Inside the cabin, top corners on the operator side, looking at the robot (paper fig. 8).
  # Orientation: looking at (-0.2, -0.5, 0.9) in `cell`.
  kinect_inner_left:
    role: inner
    width: 512
    height: 424
    fx: 365.456
    fy: 365.456
    cx: 254.878
    cy: 205.395
    rate_hz: 30.0
    min_range_m: 0.5
    max_range_m: 4.5
    xyz: [-2.35, 1.65, 2.45]
    rpy: [0.0, 0.4714, -0.7854]
  # Looking at (0.2, -0.5, 0.9).
  kinect_inner_right:
    role: inner
    width: 512
    height: 424
    fx: 365.456
    fy: 365.456
    cx: 254.878
    cy: 205.395
    rate_hz: 30.0
    min_range_m: 0.5
    max_range_m: 4.5
    xyz: [2.35, 1.65, 2.45]
    rpy: [0.0, 0.4714, -2.3562]
  # Outside, above the sliding doors, looking outwards and down at the operator 1.5-3.5 m away
  # (paper section 7.1). Looking at (-5.0, 0.6, 1.1).
  kinect_outer_left:
    role: outer
    width: 512
    height: 424
    fx: 365.456
    fy: 365.456
    cx: 254.878
    cy: 205.395
    rate_hz: 30.0
    min_range_m: 0.5
    max_range_m: 4.5
    xyz: [-2.62, 0.6, 2.4]
    rpy: [0.0, 0.4999, 3.1416]
  # Looking at (5.0, 0.6, 1.1).
  kinect_outer_right:
    role: outer
    width: 512
    height: 424
    fx: 365.456
    fy: 365.456
    cx: 254.878
    cy: 205.395
    rate_hz: 30.0
    min_range_m: 0.5
    max_range_m: 4.5
    xyz: [2.62, 0.6, 2.4]
    rpy: [0.0, 0.4999, 0.0]

scanners:
  # Two opposite corners, 0.5 m above the floor (calf height), each facing the cabin diagonal
  # (paper fig. 9). 270 deg field, 0.36 deg steps (751 beams), one scan about every 30 ms.
  scanner_1:
    xyz: [-2.40, 1.70, 0.50]
    rpy: [0.0, 0.0, -0.6163]
    angle_min_rad: -2.35619449
    angle_max_rad: 2.35619449
    angle_increment_rad: 0.00628318531
    rate_hz: 33.3
    range_min_m: 0.05
    range_max_m: 8.0
  scanner_2:
    xyz: [2.40, -1.70, 0.50]
    rpy: [0.0, 0.0, 2.5253]
    angle_min_rad: -2.35619449
    angle_max_rad: 2.35619449
    angle_increment_rad: 0.00628318531
    rate_hz: 33.3
    range_min_m: 0.05
    range_max_m: 8.0
