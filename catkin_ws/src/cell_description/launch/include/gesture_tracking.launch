<launch>
  <!-- Gesture tracking (paper section 7.1) in a given manager: a GestureTracker per outer camera
       (people, skeletons, hand states on /gestures/<camera>/people and .../markers) and the
       GestureCommander (the gesture state machine: safety/command, /gestures/state).
       Black channel (the cell's key): each tracker sends its people as telegrams on
       /gestures/<camera>/people_telegram, and the commander takes the people only from those
       (each camera's tracker by its nodelet name, ~tracker_senders) and sends its commands on
       safety/command_telegram. Parameters: config/gesture_tracking.yaml. -->
  <!-- The loaders of these nodelets only load them and wait: under /use_sim_time each would
       otherwise take /clock at the data's rate (200 Hz) and wake for nothing (README, "Distance in depth space",
       "Fewer wake-ups"). A nodelet loaded this way never uses /clock itself (the manager's time
       is the process's). -->
  <remap from="/clock" to="/clock_unused_by_nodelet_loaders"/>
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <arg name="config" default="$(find cell_description)/config/gesture_tracking.yaml" doc="tracking and gesture parameters"/>
  <arg name="key_file" default="$(optenv CELL_KEY_FILE)" doc="the cell's safety key (a file only the cell's user can read)"/>
  <arg name="frame_suffix" default="_depth_optical_frame" doc="the outer cameras' image frames are {camera}{frame_suffix}"/>
  <node pkg="nodelet" type="nodelet" name="gesture_tracker_left" args="load gesture_tracking/GestureTracker $(arg manager)"
        output="screen" required="true">
    <param name="camera" value="kinect_outer_left"/>
    <param name="optical_frame" value="kinect_outer_left$(arg frame_suffix)"/>
    <param name="config_file" value="$(arg config)"/>
    <param name="key_file" value="$(arg key_file)"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="gesture_tracker_right" args="load gesture_tracking/GestureTracker $(arg manager)"
        output="screen" required="true">
    <param name="camera" value="kinect_outer_right"/>
    <param name="optical_frame" value="kinect_outer_right$(arg frame_suffix)"/>
    <param name="config_file" value="$(arg config)"/>
    <param name="key_file" value="$(arg key_file)"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="gesture_commander" args="load gesture_tracking/GestureCommander $(arg manager)"
        output="screen" required="true">
    <param name="config_file" value="$(arg config)"/>
    <param name="key_file" value="$(arg key_file)"/>
    <rosparam param="cameras">[kinect_outer_left, kinect_outer_right]</rosparam>
    <!-- The trackers above, by their nodelet names: only their telegrams count. -->
    <rosparam param="tracker_senders">[/gesture_tracker_left, /gesture_tracker_right]</rosparam>
  </node>
</launch>
