# A person the laser scanners see: one or two leg clusters at calf height (paper section 4.2),
# followed over the scans.
uint32 id                         # the same person keeps its id from scan to scan
geometry_msgs/Point position      # cell frame, m: the floor point between the legs (z = 0)
uint8 legs                        # clusters that make this person now (0 while hidden)
float64 unseen_s                  # 0: seen in the newest scans; > 0: hidden this long, held where last seen
float64 width_m                   # widest cluster, m
bool inside_cabin
bool in_protective_zone
string[] warning_zones            # names of the active bank's warning zones the person is in
float64 robot_distance_m          # d_0: nearest point of the person's clusters to the robot's footprint, m
