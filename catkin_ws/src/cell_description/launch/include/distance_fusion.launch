<launch>
  <!-- DistanceFusion in a given manager: the minimum over the inner cameras' distances, eq. 10,
       ISO/TS 15066 S_p and the discontinuity check. Parameters: config/depth_safety.yaml.
       Topics: depth_safety/distance (cell_msgs/FusedDistance), depth_safety/markers; the same
       distances as telegrams of the black channel on depth_safety/distance_telegram (what the
       safety manager acts on), sealed with the cell's key. -->
  <!-- The loaders of these nodelets only load them and wait: under /use_sim_time each would
       otherwise take /clock at the data's rate (200 Hz) and wake for nothing (README, "Distance in depth space",
       "Fewer wake-ups"). A nodelet loaded this way never uses /clock itself (the manager's time
       is the process's). -->
  <remap from="/clock" to="/clock_unused_by_nodelet_loaders"/>
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <arg name="config" default="$(find cell_description)/config/depth_safety.yaml" doc="pipeline parameters"/>
  <arg name="key_file" default="$(optenv CELL_KEY_FILE)" doc="the cell's safety key (a file only the cell's user can read)"/>
  <arg name="frame_suffix" default="_depth_optical_frame" doc="the cameras' frames are {camera}{frame_suffix}"/>
  <node pkg="nodelet" type="nodelet" name="distance_fusion" args="load depth_safety/DistanceFusion $(arg manager)"
        output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="key_file" value="$(arg key_file)"/>
    <rosparam param="optical_frames" subst_value="true">[kinect_inner_left$(arg frame_suffix), kinect_inner_right$(arg frame_suffix)]</rosparam>
  </node>
</launch>
