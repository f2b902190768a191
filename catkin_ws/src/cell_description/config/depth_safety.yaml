# The depth-space safety pipeline of the inner cameras (paper section 6), one file for every
# nodelet of it: RobotRender, RobotFilter, Distance (per camera) and DistanceFusion. The launch
# files load it into each one's private namespace; each reads and checks all of it (an unknown key
# refuses to start, naming it) and reports its hash in /diagnostics and the fused distance.
# d_min and d_max are the safety manager's (config/safety_manager.yaml): rho_m must reach beyond
# its d_max plus hysteresis, which it checks.

# RobotRender: the virtual robot and background images.
padding_offset_m: 0.02        # robot meshes grown along their normals (m)
padding_scale: 1.0
max_joint_extrapolation_s: 0.02  # a frame may be this much newer than the joint state it is rendered at (s)
joint_max_hold_s:             # joints published slowly (the door PLC at 10 Hz): held this long (data s) instead
  sliding_door_left_joint: 0.15
  sliding_door_right_joint: 0.15
  hinged_door_left_joint: 0.15
  hinged_door_right_joint: 0.15
render_ahead: true            # render for the next frame's stamp when its joint state is in, off the frame's path

# RobotFilter: eq. 5 against the robot and the static cell, and the camera's health.
margin_m: 0.03                # a pixel counts as an obstacle only this far in front of the robot (m)
background_margin_m: 0.05     # ... and this far in front of the static cell (m)
lateral_margin_px: 4          # silhouettes jitter sideways: compare with the nearest surface within this (px)
max_depth_m: 4.5              # what removed pixels are set to (m)
min_rate_hz: 20.0             # F_th (section 6.3)
max_invalid_fraction: 0.4     # n_th / pixels: an empty cell gives 28.6 %, the operator walking in 30.0 %, a 50 % blinding 64 % (README)
max_age_s: 0.2                # no frame for this long (steady s) is a fault
max_repeats: 2                # identical frames in a row before "frozen"
calibration:                  # the live depth against the static cell rendered from the calibrated pose (README "Calibration check")
  enabled: true
  period_s: 0.5               # data seconds between two checks (RobotRender publishes the exact static cell for those frames)
  pixel_step: 4               # every 4th pixel in u and v
  max_range_m: 4.0            # static scene farther than this is left out
  foreground_m: 0.15          # live this far in front of the static cell: a person or a part, left out
  robot_margin_m: 0.05        # where the robot is within this behind the static cell (or in front): left out
  association_m: 0.15         # ICP gate, first pass ...
  final_association_m: 0.04   # ... to last pass
  iterations: 10
  min_points: 300             # fewer static points seen: undecided (no verdict either way)
  max_translation_mm: 10.0    # a camera moved by more, or turned by more, is a camera fault
  max_rotation_deg: 0.5
  max_residual_mm: 12.0       # median residual at the calibrated pose
  confirm_checks: 2           # failing checks in a row before the fault

# Distance: eqs. 6-9.
rho_m: 0.5                    # half side of the surveillance cube (eq. 8)
occlusion: nearest_on_ray     # nearest_on_ray (default) or robot_depth (the paper's d_f := d_v)
max_obstacle_depth_m: 4.49    # obstacle pixels are nearer than this (below max_depth_m)
min_neighbours: 3             # speckle removal: supporting neighbours an obstacle pixel needs
neighbour_tolerance_m: 0.05
fill_invalid_px: 2            # invalid pixels this close to an obstacle are taken as the obstacle
max_frame_age_s: 0.1          # a frame serves the joint-state recomputation this long (data s)
recompute_on_joint_states: true

# DistanceFusion: the minimum over the working cameras and eq. 10.
cameras: [kinect_inner_left, kinect_inner_right]
require_all_cameras: true     # one camera down leaves what only it sees unwatched: a camera-side fault (the scanners decide)
max_sample_age_s: 0.1         # a camera's distance stays usable this long (steady s)
max_health_age_s: 0.5
min_rate_hz_fused: 50.0       # the fused distance comes at least this often, valid or not
marker_rate_hz: 10.0
separation:                   # ISO/TS 15066 S_p, always computed and published
  use_for_d_min: false        # true: the safety manager's d_min in force = max(d_min_m, S_p); rho_m must then exceed S_p
  human_speed_mps: 1.6
  reaction_time_s: 0.1
  stopping_time_s: 0.339      # 20 -> 0 mm/s, table 1
  intrusion_m: 0.0
  sensing_uncertainty_m: 0.02
  robot_uncertainty_m: 0.01
discontinuity:                # section 6.3: faster than this is a suspected calibration/filter fault
  max_rate_mps: 4.0
  tolerance_m: 0.1
  hold_s: 1.0
  occlusion_margin_m: 0.2     # a jump into/out of an occlusion by an obstacle this far in front is the rule, no fault
