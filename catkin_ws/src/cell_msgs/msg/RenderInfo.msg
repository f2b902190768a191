# What depth_safety/RobotRender rendered a frame's virtual images from (depth_safety::RenderInputs),
# on the frame's stamp: the filter and the distance use it instead of rebuilding it (camera_info,
# TF at the stamp, joint history, cell I/O).
Header header                     # the frame's stamp and optical frame
uint32 width                      # the camera model: the pinhole of the (rectified) image, pixels
uint32 height
float64 fx
float64 fy
float64 cx
float64 cy
string root_frame                 # the description's root: where the link poses are
geometry_msgs/Transform root_T_optical
string fixed_frame                # the outputs' frame
geometry_msgs/Transform fixed_T_optical
string[] joint_names              # every joint at the frame's instant (held from the newest joint
float64[] joint_positions         # state at or before the stamp)
string tool                       # the mounted tool ("" none)
bool rendered_ahead               # made before the frame came (the same images either way)
bool calibration_due              # background_depth/exact is published for this frame too
