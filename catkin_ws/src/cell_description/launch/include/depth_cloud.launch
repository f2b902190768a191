<launch>
  <!-- A point cloud of one depth camera: depth_image_proc/point_cloud_xyz in the given manager,
       publishing /<camera>/depth/points. -->
  <arg name="camera" default="kinect_inner_left" doc="camera name"/>
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <node pkg="nodelet" type="nodelet" name="$(arg camera)_cloud" args="load depth_image_proc/point_cloud_xyz $(arg manager)">
    <remap from="camera_info" to="$(arg camera)/depth/camera_info"/>
    <remap from="image_rect" to="$(arg camera)/depth/image_raw"/>
    <remap from="points" to="$(arg camera)/depth/points"/>
  </node>
</launch>
