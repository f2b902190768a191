# Distance between one person and the robot (ground truth), with the closest points in `cell`.
string person
float64 distance_m
geometry_msgs/Point robot_point
geometry_msgs/Point person_point
string robot_link                 # the robot link (or tool) that is closest
string person_part                # the body part that is closest
