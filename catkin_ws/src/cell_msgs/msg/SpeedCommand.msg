# Speed command to the robot controller (the ABB controller with SafeMove, or its emulation in
# cell_sim). Sent by the safety manager; the controller applies its own reaction delay and ramps.
Header header

uint8 MODE_RUN = 0              # move at scaling x programmed speed, capped by speed_limit_mm_s
uint8 MODE_PROTECTIVE_STOP = 1  # Safe Tool Zone: speed 0, power stays on; moving again when RUN returns
uint8 MODE_EMERGENCY_STOP = 2   # Safe Stand Still: brakes on, power off; latched until a reset
uint8 mode

float64 scaling                 # 0..1, factor on the programmed TCP speed (eq. 10's alpha)
bool speed_limit_active         # cap the TCP speed at speed_limit_mm_s
float64 speed_limit_mm_s        # TCP speed cap, mm/s (> 0 when active)
string reason                   # why (for logs and replays)
