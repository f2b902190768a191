# A person: position, skeleton and hand states (simulator ground truth, or a tracker's estimate).
string name
geometry_msgs/Point position      # floor point under the person, cell frame, m
float64 heading_rad               # the direction the person faces, yaw from +x
bool inside_cabin
string activity                   # standing, walking, sitting, reaching, hands_raised, gone

string[] joint_names              # head, neck, shoulder_left, ... (human_model::jointName)
geometry_msgs/Point[] joints      # cell frame, m
float64[] joint_confidences       # 0..1 (1 for ground truth)

uint8 HAND_OPEN = 0
uint8 HAND_CLOSED = 1
uint8 HAND_UNKNOWN = 2
uint8 left_hand
uint8 right_hand
float64 left_hand_confidence
float64 right_hand_confidence
bool left_hand_raised              # above the shoulder, forearm up (a gesture pose)
bool right_hand_raised
