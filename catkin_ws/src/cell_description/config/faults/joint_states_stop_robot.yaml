# With the joint states split (split_joint_states:=true, as a real cell's robot driver and door
# PLC publish them): the robot driver's stop, the door PLC goes on. Its joints must be named.
description: the robot driver's joint states stopped
faults: [{at: 4.0, type: joint_states_stop, publisher: robot}]
