<launch>
  <!-- A point cloud of one depth camera: depth_image_proc/point_cloud_xyz in the given manager,
       publishing /<camera>/depth/points. -->
  <!-- The loaders of these nodelets only load them and wait: under /use_sim_time each would
       otherwise take /clock at the data's rate (200 Hz) and wake for nothing (README, "Distance in depth space",
       "Fewer wake-ups"). A nodelet loaded this way never uses /clock itself (the manager's time
       is the process's). -->
  <remap from="/clock" to="/clock_unused_by_nodelet_loaders"/>
  <arg name="camera" default="kinect_inner_left" doc="camera name"/>
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <node pkg="nodelet" type="nodelet" name="$(arg camera)_cloud" args="load depth_image_proc/point_cloud_xyz $(arg manager)">
    <remap from="camera_info" to="$(arg camera)/depth/camera_info"/>
    <remap from="image_rect" to="$(arg camera)/depth/image_raw"/>
    <remap from="points" to="$(arg camera)/depth/points"/>
  </node>
</launch>
