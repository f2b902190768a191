# A contactless command to the safety manager (paper section 7.1's gestures). It counts only from
# a publisher the safety manager's configuration names, only while communication is active, and
# never overrides a safety stop.
Header header                     # stamp: the frame that completed the gesture
uint8 ACTIVATE_COMMUNICATION = 0
uint8 DEACTIVATE_COMMUNICATION = 1
uint8 START_MOTION = 2
uint8 STOP_MOTION = 3
uint8 SPEED_LIMIT_ON = 4
uint8 SPEED_LIMIT_OFF = 5
uint8 REQUEST_ENTER = 6
uint8 command
string source                     # e.g. the camera and person it came from (for the event log)
