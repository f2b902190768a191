<launch>
  <!-- Gesture tracking (paper section 7.1) in a given manager: a GestureTracker per outer camera
       (people, skeletons, hand states on /gestures/<camera>/people and .../markers) and the
       GestureCommander (the gesture state machine: safety/command, /gestures/state).
       Parameters: config/gesture_tracking.yaml. -->
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <arg name="config" default="$(find cell_description)/config/gesture_tracking.yaml" doc="tracking and gesture parameters"/>
  <node pkg="nodelet" type="nodelet" name="gesture_tracker_left" args="load gesture_tracking/GestureTracker $(arg manager)"
        output="screen" required="true">
    <param name="camera" value="kinect_outer_left"/>
    <param name="config_file" value="$(arg config)"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="gesture_tracker_right" args="load gesture_tracking/GestureTracker $(arg manager)"
        output="screen" required="true">
    <param name="camera" value="kinect_outer_right"/>
    <param name="config_file" value="$(arg config)"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="gesture_commander" args="load gesture_tracking/GestureCommander $(arg manager)"
        output="screen" required="true">
    <param name="config_file" value="$(arg config)"/>
    <rosparam param="cameras">[kinect_outer_left, kinect_outer_right]</rosparam>
  </node>
</launch>
