# With the joint states split (split_joint_states:=true): the door PLC's stop, the robot driver
# goes on. The door joints must be named, never read as closed.
description: the door PLC's joint states stopped
faults: [{at: 4.0, type: joint_states_stop, publisher: doors}]
