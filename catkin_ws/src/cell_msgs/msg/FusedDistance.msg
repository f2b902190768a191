# The robot-obstacle distance over the working inner cameras, from depth_safety/DistanceFusion.
# The safety manager's input: it owns d_min and d_max and computes eq. 10's scaling itself.
Header header                     # stamp: the oldest robot-pose stamp among the samples used; frame_id: cell
bool valid                        # at least one working camera gave a fresh distance
string[] reasons                  # why cameras are not used, or why nothing is valid
float64 distance_m                # d_near = min over working cameras; +inf when nothing within rho
string camera                     # which camera saw d_near ("" when none)
geometry_msgs/Point robot_point   # closest pair, cell frame, m
geometry_msgs/Point obstacle_point
string robot_link

float64 rho_m                     # half side of the surveillance cube: +inf distance means "at least rho_m"
float64 protective_distance_m     # ISO/TS 15066 S_p at the current TCP speed (always computed)
bool protective_distance_in_use   # separation/use_for_d_min: the safety manager's d_min is at least S_p
float64 tcp_speed_mm_s            # the speed S_p was computed for

bool discontinuity                # section 6.3: a distance jumped faster than possible
string discontinuity_reason

string[] cameras                  # per camera, in configuration order:
bool[] camera_used                # working and fresh
float64[] camera_distances_m      # latest distance (+inf: nothing within rho, NaN: none)
time[] camera_frame_stamps        # the frame each came from

string config_hash                # of the depth pipeline's effective configuration (config/depth_safety.yaml)
