# The robot's joint states stop (controller link lost): the robot's pose is unknown to every channel.
description: joint states stopped
faults: [{at: 4.0, type: joint_states_stop}]
