# Gesture tracking on the outer cameras (gesture_tracking/GestureTracker per camera) and the
# gesture state machine (gesture_tracking/GestureCommander). Paper section 7.1.
segmentation:
  min_range_m: 0.5            # Kinect V2 range
  max_range_m: 4.5
  floor_margin_m: 0.06        # points this low are the floor
  max_height_m: 2.6           # above: not a person
  grid_cell_m: 0.1            # floor grid that groups points into people (people 0.2 m apart stay apart)
  min_person_height_m: 0.9    # a seated person's head is ~1.3 m high
  min_points: 150             # a person at 4 m still shows ~1500
  pixel_step: 1               # every pixel
  background_static_s: 120.0  # a depth held this long (data time) is the empty scene's ...
  background_tolerance_m: 0.03
  background_margin_m: 0.1    # ... and only what is this much nearer is foreground there
skeleton:
  open_relief_m: -0.003       # the hand's face against the forearm's, towards the camera: an open palm is behind it
  closed_relief_m: 0.002      # ... a fist stands out (measured: open -24.5 to -1.2 mm, closed +3.5 to +22.5 mm); unknown in between
  min_hand_points: 12         # fewer: the hand's state is unknown
  min_arm_area_m2: 0.004      # an arm away from the body shows at least this much
  raised_height_ratio: 0.12   # a raised hand is this far above its shoulder (statures)
tracking:
  gate_m: 0.6                 # the same person from frame to frame: this close on the floor
  hold_s: 1.5                 # an unseen person (hidden by a passer-by) keeps their id this long
gestures:
  hold_s:                     # each pose held this long (data time) gives its command
    activate_communication: 1.5    # right hand raised alone, open
    deactivate_communication: 1.5  # right hand raised alone, closed
    start_motion: 1.0              # both raised, both open
    stop_motion: 0.5               # both raised, both closed
    speed_limit_on: 5.0            # both raised, right open, left closed (paper: about 5 s)
    speed_limit_off: 5.0           # both raised, left open, right closed
    request_enter: 1.5             # left hand raised alone, open
  max_gap_s: 0.3              # frames without the pose tolerated within a hold (confirmation window)
  min_confidence: 0.5         # a hand state counts from this confidence
  lost_s: 2.0                 # the engaged person out of view this long: communication off
  idle_timeout_s: 120.0       # no command for this long: communication off
cameras:                      # where people count: in front of each sliding door, outside the cabin (x = -+2.5)
  kinect_outer_left:
    segmentation: {region_min: [-7.0, -3.0], region_max: [-2.6, 3.5]}
  kinect_outer_right:
    segmentation: {region_min: [2.6, -3.0], region_max: [7.0, 3.5]}
