# Robot-obstacle distance seen by one depth camera (paper eqs. 6-9), from depth_safety/Distance.
Header header                     # stamp: the robot pose's (the joint state, or the frame's own);
                                  # frame_id: the fixed frame (cell) of the *_point fields
string camera
time frame_stamp                  # the depth frame the obstacles come from
uint8 SOURCE_FRAME = 0            # computed when the frame arrived, robot as rendered for it
uint8 SOURCE_JOINT_STATE = 1      # recomputed for a newer joint state, robot points re-projected
uint8 source

bool valid                        # false: no distance (reason says why); never read as "clear"
string reason
bool obstacle_in_region           # an obstacle lies within rho of the robot
float64 distance_m                # d_near; +inf when nothing lies within rho
float64 rho_m                     # half side of the surveillance cube (eq. 8)
string occlusion                  # occlusion rule: robot_depth (the paper's) or nearest_on_ray
geometry_msgs/Point robot_point   # closest robot point, fixed frame, m
geometry_msgs/Point obstacle_point  # closest obstacle point as measured, fixed frame, m
geometry_msgs/Point occluded_point  # where the occlusion rule put it (= obstacle_point if not moved)
geometry_msgs/Point robot_point_camera     # the same three in the camera's optical frame
geometry_msgs/Point obstacle_point_camera  # (header.frame_id of the depth frame: frame_id)
geometry_msgs/Point occluded_point_camera
string frame_id                   # the camera's optical frame
bool occluded
string robot_link                 # the robot link (or mounted tool) that is closest
uint32 obstacle_pixels            # obstacle pixels of the frame (each one is considered)
uint32 robot_points               # robot points of the virtual image
float64 compute_time_s            # wall time of the distance computation
