# Demo path for `./cell run` (cell_sim/DemoMotion): the robot, the track and the doors loop
# through these waypoints. Positions in radians (revolute joints) and metres (prismatic joints),
# in the order of `joints`. Each segment is timed so that no joint exceeds `speed_fraction` of
# its URDF speed limit (smoothstep profile, at rest at every waypoint).
speed_fraction: 0.25
joints: [track_joint, joint_1, joint_2, joint_3, joint_4, joint_5, joint_6,
         sliding_door_left_joint, sliding_door_right_joint, hinged_door_left_joint, hinged_door_right_joint]
waypoints:
  # home, wrist down, doors closed
  - {positions: [0.0, 0.0, 0.0, 0.0, 0.0, 1.2, 0.0, 0.0, 0.0, 0.0, 0.0], dwell_s: 1.0}
  # facing the working table (front), tool over the part
  - {positions: [0.0, 1.5708, 0.45, -0.25, 0.0, 1.35, 0.0, 0.0, 0.0, 0.0, 0.0], dwell_s: 1.0}
  # along the track to the right, doors open (coexistence phase)
  - {positions: [1.2, 1.9, 0.25, 0.10, 0.6, 0.9, 1.0, 1.2, 1.2, 1.5, 1.5], dwell_s: 1.0}
  # back to the left, towards the tool depot, doors closing
  - {positions: [-1.3, 2.8, 0.15, -0.10, -0.4, 1.4, -1.0, 0.0, 0.0, 0.0, 0.0], dwell_s: 1.0}
tools: [spindle, fluidjet_lance, qa_head]
mounted_tool: spindle
