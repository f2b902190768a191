# The robot's joint states arrive 0.1 s late (stamped with their true time): the virtual robot
# cannot be placed at the frames' time (the depth channel faults); the scanners' robot footprint
# lags 0.1 s, within their tolerance (their joint states are stale only after max_joint_age_s).
description: joint states 0.1 s late
faults: [{at: 4.0, type: joint_states_delay, delay_s: 0.1}]
