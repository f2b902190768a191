# One calibration check of an inner camera (depth_safety/calibration_check.h): its live depth
# against the static cell rendered from its calibrated pose. Published by the camera's RobotFilter
# on <camera>/calibration after each check (every calibration/period_s of data time).
Header header                 # the checked frame's stamp and optical frame
string camera
bool decided                  # enough static scene was seen to judge
bool ok                       # this check within the limits (true when undecided)
bool faulted                  # the camera's verdict: confirm_checks failing checks in a row (its health is a fault)
uint32 points                 # static-scene points the figures are over
float64 residual_mm           # median point-to-surface distance at the calibrated pose
float64 aligned_residual_mm   # ... after the pose correction
float64 translation_mm        # pose error: how far the camera has moved
float64 rotation_deg          # pose error: by what angle
geometry_msgs/Transform correction  # true pose = calibrated pose * correction (optical frame)
float64 duration_ms           # the check's own time (steady)
string reason                 # why not ok, or why undecided
